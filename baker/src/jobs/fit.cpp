#include "gazebake_io/fit.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "gazebake/random.h"
#include "gazebake_io/text_fields.h"

namespace gazebake::io {
namespace {

std::string_view Trim(std::string_view s) { return TrimField(s); }

bool ParseNumber(std::string_view text, double& out) {
  return ParseDecimal(text, out) && std::isfinite(out);
}

// Calls `row(fields, where)` for each non-empty line after the header, which must
// equal `header`. Stops at the first error `row` returns.
template <typename Row>
Status ForEachCsvRow(const std::string& text, const std::string& source,
                     const std::vector<std::string>& header, Row row) {
  size_t position = 0;
  int number = 0;
  bool header_seen = false;
  for (std::string_view line; NextLine(text, position, line);) {
    ++number;
    const std::string where = source + ":" + std::to_string(number);
    if (number > 10'000'000) return Status::Error(where + ": more than 10,000,000 lines");
    if (line.size() > kMaxLineBytes) return Status::Error(LineTooLong(where));
    std::string_view trimmed = Trim(line);
    if (trimmed.empty()) continue;
    std::vector<std::string_view> fields;
    size_t start = 0;
    for (;;) {
      const size_t comma = trimmed.find(',', start);
      fields.push_back(Trim(trimmed.substr(
          start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (!header_seen) {
      std::string expected;
      for (const std::string& h : header) expected += (expected.empty() ? "" : ",") + h;
      bool matches = fields.size() == header.size();
      for (size_t i = 0; matches && i < header.size(); ++i) matches = fields[i] == header[i];
      if (!matches) return Status::Error(where + ": expected the header " + expected);
      header_seen = true;
      continue;
    }
    if (fields.size() != header.size()) {
      return Status::Error(where + ": expected " + std::to_string(header.size()) + " values, got " +
                           std::to_string(fields.size()));
    }
    if (Status s = row(fields, where); !s.ok()) return s;
  }
  if (!header_seen) return Status::Error(source + ": empty file (expected a CSV header)");
  return Status::Ok();
}

// Index of the session named `name`, added in first-appearance order.
template <typename SessionT>
SessionT& SessionNamed(std::vector<SessionT>& sessions, std::map<std::string, size_t>& index,
                       const std::string& name) {
  const auto [it, added] = index.emplace(name, sessions.size());
  if (added) sessions.push_back(SessionT{name, {}});
  return sessions[it->second];
}

double Percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  const double position = p * double(values.size() - 1);
  const size_t below = size_t(std::floor(position));
  const size_t above = std::min(values.size() - 1, below + 1);
  return values[below] + (position - double(below)) * (values[above] - values[below]);
}

std::string Code(Region region) { return std::string(RegionCode(region)); }

}  // namespace

Result<std::vector<Session>> ParseFixationCsv(const std::string& text, const std::string& source) {
  std::vector<Session> sessions;
  std::map<std::string, size_t> index;
  const Status status = ForEachCsvRow(
      text, source, {"session", "t0", "t1", "region"},
      [&](const std::vector<std::string_view>& f, const std::string& where) {
        if (f[0].empty()) return Status::Error(where + ": column session: empty session name");
        Fixation fixation;
        if (!ParseNumber(f[1], fixation.t0))
          return Status::Error(where + ": column t0: '" + std::string(f[1]) + "' is not a number");
        if (!ParseNumber(f[2], fixation.t1))
          return Status::Error(where + ": column t1: '" + std::string(f[2]) + "' is not a number");
        if (fixation.t1 < fixation.t0) return Status::Error(where + ": t1 is before t0");
        const auto region = RegionFromCode(f[3]);
        if (!region) {
          return Status::Error(where + ": column region: unknown region code '" +
                               std::string(f[3]) + "' (codes: PUP PLE PRE PFL PFR PN PM PDN)");
        }
        fixation.region = *region;
        Session& session = SessionNamed(sessions, index, std::string(f[0]));
        if (!session.fixations.empty() && fixation.t0 < session.fixations.back().t1) {
          return Status::Error(where + ": starts before the previous fixation of session '" +
                               session.name + "' ends");
        }
        session.fixations.push_back(fixation);
        return Status::Ok();
      });
  if (!status.ok()) return status;
  if (sessions.empty()) return Status::Error(source + ": no fixations after the header");
  return sessions;
}

Result<std::vector<RawSession>> ParseGazeSampleCsv(const std::string& text,
                                                   const std::string& source) {
  std::vector<RawSession> sessions;
  std::map<std::string, size_t> index;
  const Status status =
      ForEachCsvRow(text, source, {"session", "t", "x", "y"},
                    [&](const std::vector<std::string_view>& f, const std::string& where) {
                      if (f[0].empty())
                        return Status::Error(where + ": column session: empty session name");
                      GazeSample sample;
                      const char* names[] = {"t", "x", "y"};
                      double* targets[] = {&sample.t, &sample.x, &sample.y};
                      for (int i = 0; i < 3; ++i) {
                        if (!ParseNumber(f[size_t(i) + 1], *targets[i])) {
                          return Status::Error(where + ": column " + names[i] + ": '" +
                                               std::string(f[size_t(i) + 1]) + "' is not a number");
                        }
                      }
                      RawSession& session = SessionNamed(sessions, index, std::string(f[0]));
                      if (!session.samples.empty() && !(sample.t > session.samples.back().t)) {
                        return Status::Error(where + ": time does not increase within session '" +
                                             session.name + "'");
                      }
                      session.samples.push_back(sample);
                      return Status::Ok();
                    });
  if (!status.ok()) return status;
  if (sessions.empty()) return Status::Error(source + ": no samples after the header");
  return sessions;
}

namespace {
constexpr size_t kMaxSamplesPerWindow = 1000;
constexpr int kMaxBootstrap = 100000;
constexpr double kMaxBootstrapDraws = 2e8;
}  // namespace

Result<DetectionResult> DetectFixations(const std::vector<RawSession>& sessions,
                                        const FaceRegions& regions,
                                        const FixationDetection& detection) {
  if (!(detection.max_dispersion > 0.0 && detection.max_dispersion <= 10.0)) {
    return Status::Error("--dispersion: must be within (0, 10] m");
  }
  if (!(detection.min_duration_s >= 0.01 && detection.min_duration_s <= 2.0)) {
    return Status::Error("--min-fixation: must be within [0.01, 2] s");
  }
  DetectionResult result;
  for (const RawSession& raw : sessions) {
    Session session{raw.name, {}};
    const auto& s = raw.samples;
    size_t start = 0;
    while (start < s.size()) {
      // Grow a window to the minimum duration, then while dispersion allows.
      size_t end = start;
      while (end + 1 < s.size() && s[end].t - s[start].t < detection.min_duration_s) ++end;
      // The window is scanned once per start sample: bound it so the work is too.
      if (end - start > kMaxSamplesPerWindow) {
        return Status::Error("session '" + raw.name + "': more than " +
                             std::to_string(kMaxSamplesPerWindow) +
                             " samples within --min-fixation at t = " + std::to_string(s[start].t) +
                             " s (are the times in seconds?)");
      }
      if (s[end].t - s[start].t < detection.min_duration_s) break;
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (size_t i = start; i <= end; ++i) {
        x0 = std::min(x0, s[i].x), x1 = std::max(x1, s[i].x);
        y0 = std::min(y0, s[i].y), y1 = std::max(y1, s[i].y);
      }
      if ((x1 - x0) + (y1 - y0) > detection.max_dispersion) {
        ++start;
        continue;
      }
      while (end + 1 < s.size()) {
        const GazeSample& next = s[end + 1];
        const double nx0 = std::min(x0, next.x), nx1 = std::max(x1, next.x);
        const double ny0 = std::min(y0, next.y), ny1 = std::max(y1, next.y);
        if ((nx1 - nx0) + (ny1 - ny0) > detection.max_dispersion) break;
        x0 = nx0, x1 = nx1, y0 = ny0, y1 = ny1;
        ++end;
      }
      double cx = 0.0, cy = 0.0;
      for (size_t i = start; i <= end; ++i) cx += s[i].x, cy += s[i].y;
      const double n = double(end - start + 1);
      if (const auto region = regions.RegionAt(cx / n, cy / n)) {
        session.fixations.push_back({s[start].t, s[end].t, *region});
      } else {
        ++result.dropped_outside_regions;
      }
      start = end + 1;
    }
    if (session.fixations.empty()) {
      return Status::Error("session '" + raw.name + "': no fixation detected in any region");
    }
    result.sessions.push_back(std::move(session));
  }
  return result;
}

Result<FitResult> FitModel(const std::vector<Session>& sessions, const FitOptions& options) {
  if (sessions.empty()) return Status::Error("no sessions to fit");
  if (!(options.smoothing >= 0.0) || !std::isfinite(options.smoothing) || options.smoothing > 1e6) {
    return Status::Error("--smoothing: must be within [0, 1e6]");
  }
  if (options.bootstrap < 0 || options.bootstrap > kMaxBootstrap) {
    return Status::Error("--bootstrap: must be within [0, " + std::to_string(kMaxBootstrap) + "]");
  }
  size_t fixation_count = 0;
  for (const Session& session : sessions) fixation_count += session.fixations.size();
  if (double(options.bootstrap) * double(fixation_count) > kMaxBootstrapDraws) {
    return Status::Error("--bootstrap: " + std::to_string(options.bootstrap) + " resamples of " +
                         std::to_string(fixation_count) +
                         " fixations is more work than gazebake does (at most 2e8 draws)");
  }
  FitResult result;
  std::array<std::vector<double>, kRegionCount> durations;
  for (const Session& session : sessions) {
    if (session.fixations.empty()) return Status::Error("session '" + session.name + "' is empty");
    ++result.initial_counts[size_t(RegionIndex(session.fixations.front().region))];
    for (size_t i = 0; i < session.fixations.size(); ++i) {
      const Fixation& f = session.fixations[i];
      ++result.fixation_counts[size_t(RegionIndex(f.region))];
      durations[size_t(RegionIndex(f.region))].push_back(f.t1 - f.t0);
      // Transitions within a session only: a new session is not a step of the chain.
      if (i > 0) {
        ++result.transition_counts[size_t(RegionIndex(session.fixations[i - 1].region))]
                                  [size_t(RegionIndex(f.region))];
      }
    }
  }
  const GazeModel paper = PaperModel();
  GazeModel& model = result.model;
  model = paper;
  model.name = options.name;
  // A fit is a Markov chain: the paper's, re-estimated.
  MarkovSequence& sequence = std::get<MarkovSequence>(model.sequence);
  // The initial region: the most frequent first region (ties: the paper's order).
  sequence.initial_region = kAllRegions[size_t(
      std::max_element(result.initial_counts.begin(), result.initial_counts.end()) -
      result.initial_counts.begin())];
  std::string missing_rows;
  for (int from = 0; from < kRegionCount; ++from) {
    double total = 0.0;
    for (int to = 0; to < kRegionCount; ++to)
      total += result.transition_counts[size_t(from)][size_t(to)];
    total += kRegionCount * options.smoothing;
    if (total == 0.0) {
      missing_rows += (missing_rows.empty() ? "" : ", ") + Code(kAllRegions[size_t(from)]);
      continue;
    }
    for (int to = 0; to < kRegionCount; ++to) {
      sequence.transitions[size_t(from)][size_t(to)] =
          (result.transition_counts[size_t(from)][size_t(to)] + options.smoothing) / total;
    }
  }
  if (!missing_rows.empty()) {
    return Status::Error("no transitions from " + missing_rows +
                         ": their rows cannot be estimated (use --smoothing to give them one)");
  }
  std::string sparse;
  for (Region region : kAllRegions) {
    const auto& d = durations[size_t(RegionIndex(region))];
    DurationModel& duration = sequence.durations[size_t(RegionIndex(region))];
    if (d.size() < 2) {
      if (!options.allow_sparse) {
        sparse += (sparse.empty() ? "" : ", ") + Code(region);
        continue;
      }
      duration = std::get<MarkovSequence>(paper.sequence).durations[size_t(RegionIndex(region))];
      result.flags.push_back(
          Code(region) + ": " + std::to_string(d.size()) +
          " fixations; durations taken from the paper's Table 1 (--allow-sparse)");
      continue;
    }
    double mean = 0.0;
    for (double x : d) mean += x;
    mean /= double(d.size());
    double squares = 0.0;
    for (double x : d) squares += (x - mean) * (x - mean);
    duration.distribution = DurationDistribution::kLogNormal;
    duration.mean_s = mean;
    duration.sd_s = std::sqrt(squares / double(d.size() - 1));
    duration.floor_s = 0.0;
    if (!(mean > 0.0)) return Status::Error(Code(region) + ": fixations of zero length only");
  }
  if (!sparse.empty()) {
    return Status::Error(
        "fewer than 2 fixations on " + sparse +
        ": their durations cannot be estimated (use --allow-sparse to take Table 1's)");
  }
  for (Region region : kAllRegions) {
    const int n = result.fixation_counts[size_t(RegionIndex(region))];
    if (n < options.few_observations) {
      result.flags.push_back(Code(region) + ": only " + std::to_string(n) +
                             " fixations (fewer than " + std::to_string(options.few_observations) +
                             "): estimates are rough");
    }
  }
  int total_fixations = 0;
  for (int n : result.fixation_counts) total_fixations += n;
  model.description =
      "Fitted by gazebake fit from " + std::to_string(sessions.size()) + " session(s), " +
      std::to_string(total_fixations) + " fixations" +
      (options.smoothing > 0 ? ", additive smoothing " + std::to_string(options.smoothing) : "") +
      ".";
  if (Status s = ValidateModel(model); !s.ok())
    return Status::Error("the fitted model: " + s.message());

  if (options.bootstrap > 0) {
    Rng rng(options.seed, RandomStream::kBootstrap);
    std::array<std::array<std::vector<double>, kRegionCount>, kRegionCount> p_samples;
    std::array<std::vector<double>, kRegionCount> mean_samples, sd_samples;
    for (int b = 0; b < options.bootstrap; ++b) {
      for (int from = 0; from < kRegionCount; ++from) {
        const auto& counts = result.transition_counts[size_t(from)];
        int n = 0;
        for (int c : counts) n += c;
        std::array<double, kRegionCount> weights{};
        for (int to = 0; to < kRegionCount; ++to) weights[size_t(to)] = counts[size_t(to)];
        std::array<int, kRegionCount> resampled{};
        if (n > 0) {
          for (int k = 0; k < n; ++k) ++resampled[size_t(rng.Categorical(weights))];
        }
        const double total = n + kRegionCount * options.smoothing;
        for (int to = 0; to < kRegionCount; ++to) {
          p_samples[size_t(from)][size_t(to)].push_back(
              total > 0 ? (resampled[size_t(to)] + options.smoothing) / total : 0.0);
        }
      }
      for (int r = 0; r < kRegionCount; ++r) {
        const auto& d = durations[size_t(r)];
        if (d.size() < 2) continue;
        double mean = 0.0, squares = 0.0;
        std::vector<double> pick(d.size());
        for (double& x : pick)
          x = d[size_t(std::min<double>(double(d.size() - 1),
                                        std::floor(rng.Uniform01() * double(d.size()))))];
        for (double x : pick) mean += x;
        mean /= double(pick.size());
        for (double x : pick) squares += (x - mean) * (x - mean);
        mean_samples[size_t(r)].push_back(mean);
        sd_samples[size_t(r)].push_back(std::sqrt(squares / double(pick.size() - 1)));
      }
    }
    for (int from = 0; from < kRegionCount; ++from) {
      for (int to = 0; to < kRegionCount; ++to) {
        const auto& v = p_samples[size_t(from)][size_t(to)];
        result.transition_intervals[size_t(from)][size_t(to)] = {Percentile(v, 0.025),
                                                                 Percentile(v, 0.975)};
      }
      if (!mean_samples[size_t(from)].empty()) {
        result.mean_intervals[size_t(from)] = {Percentile(mean_samples[size_t(from)], 0.025),
                                               Percentile(mean_samples[size_t(from)], 0.975)};
        result.sd_intervals[size_t(from)] = {Percentile(sd_samples[size_t(from)], 0.025),
                                             Percentile(sd_samples[size_t(from)], 0.975)};
      }
    }
  }
  return result;
}

std::string FitReport(const FitResult& result, const FitOptions& options) {
  std::ostringstream out;
  char buffer[160];
  out << "transition counts (rows: from, columns: to):\n     ";
  for (Region to : kAllRegions) {
    std::snprintf(buffer, sizeof(buffer), "%6s", Code(to).c_str());
    out << buffer;
  }
  out << "\n";
  for (Region from : kAllRegions) {
    std::snprintf(buffer, sizeof(buffer), "%-5s", Code(from).c_str());
    out << buffer;
    for (Region to : kAllRegions) {
      std::snprintf(buffer, sizeof(buffer), "%6d",
                    result.transition_counts[size_t(RegionIndex(from))][size_t(RegionIndex(to))]);
      out << buffer;
    }
    out << "\n";
  }
  out << "fixations per region (duration mean and SD, seconds";
  out << (options.bootstrap > 0 ? "; bootstrap 95% intervals" : "") << "):\n";
  for (Region region : kAllRegions) {
    const int r = RegionIndex(region);
    const DurationModel& d = std::get<MarkovSequence>(result.model.sequence).durations[size_t(r)];
    std::snprintf(buffer, sizeof(buffer), "  %-4s n=%-6d mean %.4f  SD %.4f", Code(region).c_str(),
                  result.fixation_counts[size_t(r)], d.mean_s, d.sd_s);
    out << buffer;
    if (options.bootstrap > 0 && result.fixation_counts[size_t(r)] >= 2) {
      std::snprintf(buffer, sizeof(buffer), "  mean [%.4f, %.4f]  SD [%.4f, %.4f]",
                    result.mean_intervals[size_t(r)].low, result.mean_intervals[size_t(r)].high,
                    result.sd_intervals[size_t(r)].low, result.sd_intervals[size_t(r)].high);
      out << buffer;
    }
    out << "\n";
  }
  if (options.bootstrap > 0) {
    out << "transition probabilities with bootstrap 95% intervals (" << options.bootstrap
        << " resamples):\n";
    for (Region from : kAllRegions) {
      out << "  " << Code(from) << ":";
      for (Region to : kAllRegions) {
        const Interval& i =
            result.transition_intervals[size_t(RegionIndex(from))][size_t(RegionIndex(to))];
        std::snprintf(buffer, sizeof(buffer), " %s %.3f [%.3f,%.3f]", Code(to).c_str(),
                      std::get<MarkovSequence>(result.model.sequence)
                          .transitions[size_t(RegionIndex(from))][size_t(RegionIndex(to))],
                      i.low, i.high);
        out << buffer;
      }
      out << "\n";
    }
  }
  out << "initial region: " << Code(std::get<MarkovSequence>(result.model.sequence).initial_region)
      << "\n";
  for (const std::string& flag : result.flags) out << "note: " << flag << "\n";
  return out.str();
}

}  // namespace gazebake::io
