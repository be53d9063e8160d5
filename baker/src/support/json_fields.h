#pragma once
// Reading JSON objects field by field, with errors that name the field's path
// (e.g. "walk.json: keyframes[3].rotation") and unknown fields rejected.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "gazebake/gaze_math.h"
#include "gazebake/status.h"
#include "support/json_depth.h"

namespace gazebake::io {

// "line:column" (1-based) of byte `offset` in `text`.
std::string LineColumn(std::string_view text, size_t offset);

// Runs `parse` (an nlohmann parse, which throws) and turns its exceptions into
// ParseJsonText's messages: a syntax error names the place `line_column(byte)`
// gives for the 0-based offset; a number out of range (1e400) has no position.
template <typename Json, typename Parse, typename LineColumnOf>
Result<Json> ParseReportingPlace(const std::string& source, Parse parse, LineColumnOf line_column) {
  try {
    return parse();
  } catch (const nlohmann::json::parse_error& error) {
    const size_t byte = error.byte == 0 ? 0 : error.byte - 1;
    return Status::Error(source + ":" + line_column(byte) + ": invalid JSON");
  } catch (const nlohmann::json::out_of_range&) {
    return Status::Error(source + ": a number is out of range (beyond ±1.8e308)");
  } catch (const nlohmann::json::exception&) {
    return Status::Error(source + ": invalid JSON");
  }
}

// Parses text as JSON; a syntax error, a number out of range (1e400) or nesting
// deeper than kMaxJsonDepth names the source, line and column. Never throws.
Result<nlohmann::json> ParseJsonText(const std::string& text, const std::string& source);
// The same, keeping the order of object members (for files gazebake rewrites).
Result<nlohmann::ordered_json> ParseOrderedJsonText(const std::string& text,
                                                    const std::string& source);

class JsonObject {
 public:
  // `path` is the field path used in messages; empty for the document root.
  JsonObject(const nlohmann::json& value, std::string source, std::string path);

  // Each getter fails when the field has the wrong type; `optional` getters leave
  // `out` unchanged when the field is absent.
  Status Number(const std::string& key, double& out, bool required) const;
  // A finite number within [low, high].
  Status NumberIn(const std::string& key, double& out, double low, double high,
                  bool required) const;
  // A whole number within [low, high] (1e3 counts; 1.5 and "3" do not).
  Status Integer(const std::string& key, int64_t& out, int64_t low, int64_t high,
                 bool required) const;
  Status Unsigned(const std::string& key, uint64_t& out, bool required) const;
  // An array of at most `max_count` finite numbers.
  Status NumberArray(const std::string& key, std::vector<double>& out, size_t max_count,
                     bool required) const;
  Status Boolean(const std::string& key, bool& out, bool required) const;
  Status String(const std::string& key, std::string& out, bool required) const;
  Status Vector3(const std::string& key, Vec3& out, bool required) const;
  // [x, y, z, w] within 1e-3 of unit length, returned normalised.
  Status UnitQuaternion(const std::string& key, Quat& out, bool required) const;
  Status Object(const std::string& key, const nlohmann::json*& out, bool required) const;
  Status Array(const std::string& key, const nlohmann::json*& out, bool required) const;
  // Fails on any field not in `known`.
  Status OnlyFields(const std::set<std::string>& known) const;

  std::string FieldName(const std::string& key) const;
  Status Error(const std::string& key, const std::string& what) const;
  const std::string& source() const { return source_; }
  bool Has(const std::string& key) const { return value_.contains(key); }

 private:
  const nlohmann::json& value_;
  std::string source_;
  std::string path_;
};

// An error for an object that is not a JSON object at all.
Status ExpectObject(const nlohmann::json& value, const std::string& source,
                    const std::string& path);

}  // namespace gazebake::io
