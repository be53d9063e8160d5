#include "gazebake_io/pictures.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "gazebake_io/file_io.h"
#include "gazebake_io/text_fields.h"

namespace gazebake::io {
namespace {

struct Colour {
  double r, g, b;
};

// One colour per region, in Region order (PUP PLE PRE PFL PFR PN PM PDN).
constexpr std::array<Colour, kRegionCount> kRegionColours = {{{0.55, 0.35, 0.75},
                                                              {0.15, 0.45, 0.85},
                                                              {0.10, 0.70, 0.85},
                                                              {0.95, 0.60, 0.15},
                                                              {0.95, 0.80, 0.20},
                                                              {0.85, 0.20, 0.25},
                                                              {0.30, 0.70, 0.30},
                                                              {0.55, 0.45, 0.35}}};

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// Draws with `draw` on a surface of the kind `out_path` names (.svg or .png):
// the picture's bytes.
template <typename Draw>
Result<std::string> RenderBytes(const std::string& out_path, int width, int height, Draw draw) {
  const std::string extension = LowerAscii(std::filesystem::path(out_path).extension().string());
  if (extension != ".svg" && extension != ".png") {
    return Status::Error(out_path + ": the picture must be .svg or .png");
  }
  std::string bytes;
  cairo_surface_t* surface =
      extension == ".svg"
          ? cairo_svg_surface_create_for_stream(AppendToString, &bytes, width, height)
          : cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  draw(cr);
  cairo_destroy(cr);
  if (extension == ".png") cairo_surface_write_to_png_stream(surface, AppendToString, &bytes);
  cairo_surface_finish(surface);
  const cairo_status_t status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    return Status::Error(out_path + ": drawing failed (" + cairo_status_to_string(status) + ")");
  }
  return bytes;
}

// The same, written atomically to `out_path`.
template <typename Draw>
Status RenderTo(const std::string& out_path, int width, int height, Draw draw) {
  Result<std::string> bytes = RenderBytes(out_path, width, height, draw);
  if (!bytes.ok()) return bytes.status();
  return WriteFileAtomically(out_path, bytes.value());
}

void Text(cairo_t* cr, double x, double y, const std::string& text, double size,
          bool centred = false) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  cairo_move_to(cr, centred ? x - extents.width / 2 - extents.x_bearing : x, y);
  cairo_show_text(cr, text.c_str());
}

std::string Format(double value, const char* format) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// A tick step of 1, 2 or 5 times a power of ten giving about `count` ticks.
double NiceStep(double span, int count) {
  const double raw = span / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10 * power;
}

struct PlotArea {
  double left, top, width, height;
  double t0, t1, v0, v1;
  double X(double t) const { return left + (t - t0) / (t1 - t0) * width; }
  double Y(double v) const { return top + height - (v - v0) / (v1 - v0) * height; }
};

// A line over time, reduced to each pixel column's extremes when there are
// more samples than pixels, so long tracks stay readable and small.
void Line(cairo_t* cr, const PlotArea& area, const std::vector<double>& t,
          const std::vector<double>& v, Colour colour) {
  cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
  cairo_set_line_width(cr, 1.2);
  const size_t n = t.size();
  if (n == 0) return;
  if (n <= size_t(area.width) * 2) {
    cairo_move_to(cr, area.X(t[0]), area.Y(v[0]));
    for (size_t i = 1; i < n; ++i) cairo_line_to(cr, area.X(t[i]), area.Y(v[i]));
  } else {
    size_t i = 0;
    bool first = true;
    for (int column = 0; column < int(area.width); ++column) {
      const double column_end = area.t0 + (column + 1) * (area.t1 - area.t0) / area.width;
      double low = 1e300, high = -1e300;
      for (; i < n && t[i] <= column_end; ++i) {
        low = std::min(low, v[i]);
        high = std::max(high, v[i]);
      }
      if (low > high) continue;
      const double x = area.left + column + 0.5;
      if (first)
        cairo_move_to(cr, x, area.Y(low));
      else
        cairo_line_to(cr, x, area.Y(low));
      cairo_line_to(cr, x, area.Y(high));
      first = false;
    }
  }
  cairo_stroke(cr);
}

void Axes(cairo_t* cr, const PlotArea& area, const std::string& label) {
  cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, area.left, area.top, area.width, area.height);
  cairo_stroke(cr);
  const double step = NiceStep(area.v1 - area.v0, 4);
  cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
  for (double v = std::ceil(area.v0 / step) * step; v <= area.v1 + 1e-9; v += step) {
    cairo_move_to(cr, area.left, area.Y(v));
    cairo_line_to(cr, area.left + area.width, area.Y(v));
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  for (double v = std::ceil(area.v0 / step) * step; v <= area.v1 + 1e-9; v += step) {
    Text(cr, area.left - 42, area.Y(v) + 4, Format(std::fabs(v) < 1e-9 ? 0.0 : v, "%g"), 11);
  }
  Text(cr, area.left, area.top - 6, label, 13);
}

void TimeTicks(cairo_t* cr, const PlotArea& area) {
  const double step = NiceStep(area.t1 - area.t0, 10);
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  for (double t = std::ceil(area.t0 / step) * step; t <= area.t1 + 1e-9; t += step) {
    cairo_move_to(cr, area.X(t), area.top + area.height);
    cairo_line_to(cr, area.X(t), area.top + area.height + 5);
    cairo_stroke(cr);
    Text(cr, area.X(t), area.top + area.height + 18, Format(t, "%g") + " s", 11, true);
  }
}

std::pair<double, double> Range(const std::vector<double>& a, const std::vector<double>& b,
                                double at_least) {
  double low = -at_least, high = at_least;
  for (const auto* values : {&a, &b}) {
    for (double v : *values) {
      low = std::min(low, v);
      high = std::max(high, v);
    }
  }
  const double margin = 0.05 * (high - low);
  return {low - margin, high + margin};
}

// A palette for targets (repeating past its end) and the aversions' grey.
constexpr Colour kTargetColours[] = {{0.16, 0.47, 0.71}, {0.84, 0.37, 0.0},  {0.0, 0.62, 0.45},
                                     {0.8, 0.47, 0.65},  {0.94, 0.89, 0.26}, {0.34, 0.71, 0.91}};
constexpr Colour kAversionColour{0.35, 0.35, 0.35};

Colour TargetColour(int target) {
  return kTargetColours[size_t(target) % (sizeof kTargetColours / sizeof kTargetColours[0])];
}

// The gaze's target per fixation (aversions grey) in `area`, under a strip of
// the speaker's colour (the character's black); a legend at the top right.
void DrawSceneBands(cairo_t* cr, const LoadedTrack& loaded, const PlotArea& area) {
  const Scene& scene = *loaded.header.scene;
  for (const GazeEvent& e : loaded.track.events) {
    if (e.type != EventType::kFixation) continue;
    const Colour c = e.aversion != Aversion::kNone ? kAversionColour : TargetColour(e.target);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_rectangle(cr, area.X(e.t0), area.top + 4, std::max(0.5, area.X(e.t1) - area.X(e.t0)),
                    area.height - 4);
    cairo_fill(cr);
  }
  for (const Utterance& u : scene.conversation) {
    const double x0 = area.X(std::max(u.t0, area.t0)), x1 = area.X(std::min(u.t1, area.t1));
    if (!(x1 > x0)) continue;
    const Colour c =
        u.speaker == kCharacterSpeaks ? Colour{0.0, 0.0, 0.0} : TargetColour(u.speaker);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_rectangle(cr, x0, area.top, x1 - x0, 3);
    cairo_fill(cr);
  }
  double x = area.left + 840;
  auto entry = [&](const Colour& c, const std::string& label) {
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_rectangle(cr, x, 43, 12, 12);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    Text(cr, x + 16, 53, label, 12);
    x += 24 + 7.0 * static_cast<double>(label.size());
  };
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  Text(cr, x, 53, "looking at (strip above: who speaks):", 12);
  x += 230;
  for (size_t i = 0; i < scene.targets.size(); ++i)
    entry(TargetColour(int(i)), scene.targets[i].id);
  entry(kAversionColour, "aversion");
  entry({0.0, 0.0, 0.0}, "self speaks");
}

}  // namespace

TrackKeep PictureTrackKeep() {
  TrackKeep keep;
  keep.rotations = false;
  keep.torso_yaw = false;
  keep.lids = false;
  keep.bones = false;
  return keep;
}

Status WritePreview(const LoadedTrack& loaded, const std::string& out_path) {
  const GazeTrack& track = loaded.track;
  const TrackFrames& f = track.frames;
  if (f.size() < 2) return Status::Error(out_path + ": the track has fewer than two frames");
  const int width = 1600, height = 940;
  const double left = 70, plot_width = width - left - 40;
  const double t0 = f.t.front(), t1 = f.t.back();
  return RenderTo(out_path, width, height, [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    Text(cr, left, 28,
         "gazebake preview: model " + loaded.header.model_name + ", seed " +
             std::to_string(loaded.header.seed) + ", " + Format(t1 - t0, "%.3g") + " s at " +
             Format(loaded.header.fps, "%g") + " fps",
         16);
    // Fixations by region, in a band; legend beside. A scene's track also
    // gets a band of what the gaze is on, under a strip of who speaks.
    const bool scene = loaded.header.scene.has_value() && f.gaze_target.size() == f.size();
    const PlotArea band{left, 60, plot_width, scene ? 20.0 : 34.0, t0, t1, 0, 1};
    if (scene) DrawSceneBands(cr, loaded, PlotArea{left, 86, plot_width, 22, t0, t1, 0, 1});
    for (const GazeEvent& e : track.events) {
      if (e.type != EventType::kFixation) continue;
      const Colour c =
          e.region ? kRegionColours[size_t(RegionIndex(*e.region))] : Colour{0.6, 0.6, 0.6};
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_rectangle(cr, band.X(e.t0), band.top, std::max(0.5, band.X(e.t1) - band.X(e.t0)),
                      band.height);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    Text(cr, left, band.top - 6, "fixations by region", 13);
    for (int r = 0; r < kRegionCount; ++r) {
      const double x = left + 180 + r * 80;
      const Colour c = kRegionColours[size_t(r)];
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_rectangle(cr, x, band.top - 17, 12, 12);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
      Text(cr, x + 16, band.top - 7, std::string(RegionCode(kAllRegions[size_t(r)])), 12);
    }
    // Eye angles, head angles, blink.
    const auto eye_range = Range(f.eye_yaw_deg, f.eye_pitch_deg, 20);
    const PlotArea eye{left, 130, plot_width, 220, t0, t1, eye_range.first, eye_range.second};
    Axes(cr, eye, "eyes relative to the head (degrees): yaw (blue), pitch (red)");
    Line(cr, eye, f.t, f.eye_yaw_deg, {0.1, 0.35, 0.8});
    Line(cr, eye, f.t, f.eye_pitch_deg, {0.85, 0.2, 0.2});
    const auto head_range = Range(f.head_yaw_deg, f.head_pitch_deg, 10);
    const PlotArea head{left, 390, plot_width, 220, t0, t1, head_range.first, head_range.second};
    Axes(cr, head,
         "head relative to the body (degrees): yaw (blue), pitch (red); head shifts shaded");
    cairo_set_source_rgba(cr, 0.2, 0.6, 0.2, 0.12);
    for (const GazeEvent& e : track.events) {
      if (e.type != EventType::kHeadShift) continue;
      cairo_rectangle(cr, head.X(e.t0), head.top, std::max(0.5, head.X(e.t1) - head.X(e.t0)),
                      head.height);
      cairo_fill(cr);
    }
    Line(cr, head, f.t, f.head_yaw_deg, {0.1, 0.35, 0.8});
    Line(cr, head, f.t, f.head_pitch_deg, {0.85, 0.2, 0.2});
    const PlotArea blink{left, 650, plot_width, 120, t0, t1, -0.05, 1.05};
    Axes(cr, blink,
         "eyelid closure (0 open, 1 closed); blinks: spontaneous (grey), on gaze shifts (orange)");
    for (const GazeEvent& e : track.events) {
      if (e.type != EventType::kBlink) continue;
      if (e.cause == BlinkCause::kGazeShift)
        cairo_set_source_rgb(cr, 0.95, 0.55, 0.1);
      else
        cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
      const double x = blink.X(e.t0);
      cairo_move_to(cr, x, blink.top + blink.height + 2);
      cairo_line_to(cr, x - 5, blink.top + blink.height + 11);
      cairo_line_to(cr, x + 5, blink.top + blink.height + 11);
      cairo_close_path(cr);
      cairo_fill(cr);
    }
    Line(cr, blink, f.t, f.blink, {0.25, 0.25, 0.25});
    const PlotArea time_axis{left, 650, plot_width, 140, t0, t1, 0, 1};
    TimeTicks(cr, time_axis);
    // Counts.
    size_t fixations = 0, blinks = 0, shifts = 0;
    for (const GazeEvent& e : track.events) {
      fixations += e.type == EventType::kFixation;
      blinks += e.type == EventType::kBlink;
      shifts += e.type == EventType::kHeadShift;
    }
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    Text(cr, left, height - 40,
         std::to_string(fixations) + " fixations, " + std::to_string(blinks) + " blinks, " +
             std::to_string(shifts) + " head shifts",
         13);
  });
}

namespace {

// Whether frame i's gaze is on a face the heat map draws (see AccumulateHeatmap).
class FaceFrames {
 public:
  FaceFrames(const LoadedTrack& loaded, const std::string& target_id) : loaded_(loaded) {
    const std::optional<Scene>& scene = loaded.header.scene;
    if (!scene || loaded.track.frames.gaze_target.size() != loaded.track.frames.size()) return;
    scene_ = true;
    for (const SceneTarget& target : scene->targets) {
      drawn_.push_back(target.kind == TargetKind::kPerson &&
                       (target_id.empty() || target.id == target_id));
    }
  }
  bool operator()(size_t i) const {
    if (!scene_) return true;
    const TrackFrames& f = loaded_.track.frames;
    const int target = f.gaze_target[i];
    return f.gaze_averted[i] == 0 && target >= 0 && size_t(target) < drawn_.size() &&
           drawn_[size_t(target)];
  }

 private:
  const LoadedTrack& loaded_;
  bool scene_ = false;
  std::vector<bool> drawn_;
};

}  // namespace

Status CheckHeatmapTarget(const LoadedTrack& loaded, const std::string& target_id) {
  if (target_id.empty()) return Status::Ok();
  if (loaded.header.scene) {
    for (const SceneTarget& target : loaded.header.scene->targets) {
      if (target.id != target_id) continue;
      if (target.kind == TargetKind::kPerson) return Status::Ok();
      return Status::Error("--target: '" + target_id + "' is an object, not a face");
    }
  }
  return Status::Error("--target: '" + target_id + "' is not a person of the track's scene");
}

HeatmapGrid AccumulateHeatmap(const LoadedTrack& loaded, const std::string& target_id) {
  HeatmapGrid grid;
  grid.seconds.assign(size_t(grid.width) * size_t(grid.height), 0.0);
  const TrackFrames& f = loaded.track.frames;
  // The caller kept the gaze point (PictureTrackKeep).
  assert(f.gaze_face_x.size() == f.size() && f.gaze_face_y.size() == f.size());
  const double dt = 1.0 / loaded.header.fps;
  const FaceFrames on_face(loaded, target_id);
  for (size_t i = 0; i < f.size(); ++i) {
    grid.total_seconds += dt;
    if (!on_face(i)) continue;
    const int cx = int(std::floor((f.gaze_face_x[i] - grid.x0) / grid.cell));
    const int cy = int(std::floor((f.gaze_face_y[i] - grid.y0) / grid.cell));
    if (cx < 0 || cy < 0 || cx >= grid.width || cy >= grid.height) continue;
    grid.seconds[size_t(cy) * size_t(grid.width) + size_t(cx)] += dt;
  }
  return grid;
}

std::array<double, kRegionCount> RegionShares(const LoadedTrack& loaded, const FaceRegions& regions,
                                              const std::string& target_id) {
  std::array<double, kRegionCount> shares{};
  const TrackFrames& f = loaded.track.frames;
  if (f.size() == 0) return shares;
  const FaceFrames on_face(loaded, target_id);
  for (size_t i = 0; i < f.size(); ++i) {
    if (!on_face(i)) continue;
    if (const auto region = regions.RegionAt(f.gaze_face_x[i], f.gaze_face_y[i])) {
      shares[size_t(RegionIndex(*region))] += 1.0;
    }
  }
  for (double& share : shares) share /= double(f.size());
  return shares;
}

Result<std::string> RenderHeatmap(const LoadedTrack& loaded, const FaceRegions& regions,
                                  const std::string& out_path, const std::string& target_id) {
  if (loaded.track.frames.size() == 0) return Status::Error(out_path + ": the track has no frames");
  if (Status s = CheckHeatmapTarget(loaded, target_id); !s.ok()) return s;
  HeatmapGrid grid = AccumulateHeatmap(loaded, target_id);
  // Blurred for the picture (Gaussian, sigma 3 mm); the shares use the raw points.
  const double sigma_cells = 0.003 / grid.cell;
  const int radius = int(std::ceil(3 * sigma_cells));
  std::vector<double> kernel;
  for (int k = -radius; k <= radius; ++k)
    kernel.push_back(std::exp(-0.5 * k * k / (sigma_cells * sigma_cells)));
  auto blur = [&](const std::vector<double>& in, bool horizontal) {
    std::vector<double> out(in.size(), 0.0);
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        double sum = 0.0;
        for (int k = -radius; k <= radius; ++k) {
          const int sx = horizontal ? x + k : x;
          const int sy = horizontal ? y : y + k;
          if (sx < 0 || sy < 0 || sx >= grid.width || sy >= grid.height) continue;
          sum +=
              kernel[size_t(k) + size_t(radius)] * in[size_t(sy) * size_t(grid.width) + size_t(sx)];
        }
        out[size_t(y) * size_t(grid.width) + size_t(x)] = sum;
      }
    }
    return out;
  };
  const std::vector<double> smooth = blur(blur(grid.seconds, true), false);
  const double peak = std::max(1e-12, *std::max_element(smooth.begin(), smooth.end()));
  const std::array<double, kRegionCount> shares = RegionShares(loaded, regions, target_id);

  const int width = 760, height = 920;
  const double scale = 2500;  // pixels per metre
  // Drawn as the character sees the viewer: the viewer's right (+X) on the left.
  auto px = [&](double x) { return width / 2.0 - x * scale; };
  auto py = [&](double y) { return 490 - y * scale; };
  return RenderBytes(out_path, width, height, [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    Text(cr, 20, 30,
         "gazebake heat map: model " + loaded.header.model_name + ", seed " +
             std::to_string(loaded.header.seed) + ", " + Format(loaded.header.duration_s, "%.4g") +
             " s of gaze",
         16);
    Text(cr, 20, 52, "the viewer's face as the character sees it (viewer's right on the left)", 12);
    // Face outline.
    const FaceRect& face = regions.face;
    cairo_new_path(cr);
    cairo_save(cr);
    cairo_translate(cr, (px(face.x0) + px(face.x1)) / 2, (py(face.y0) + py(face.y1)) / 2);
    cairo_scale(cr, (px(face.x0) - px(face.x1)) / 2, (py(face.y0) - py(face.y1)) / 2);
    cairo_arc(cr, 0, 0, 1, 0, 2 * kPi);
    cairo_restore(cr);
    cairo_set_source_rgb(cr, 0.97, 0.93, 0.88);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.5, 0.45);
    cairo_set_line_width(cr, 2);
    cairo_stroke(cr);
    // Heat: colour from transparent blue through yellow to red.
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        const double v = smooth[size_t(y) * size_t(grid.width) + size_t(x)] / peak;
        if (v < 0.01) continue;
        const double r = std::clamp(2.0 * v, 0.0, 1.0);
        const double g = std::clamp(v < 0.5 ? 2.0 * v : 2.0 - 2.0 * v, 0.0, 1.0);
        const double b = std::clamp(1.0 - 2.0 * v, 0.0, 1.0);
        cairo_set_source_rgba(cr, r, g, b, 0.25 + 0.65 * v);
        const double gx = grid.x0 + x * grid.cell;
        const double gy = grid.y0 + y * grid.cell;
        cairo_rectangle(cr, px(gx + grid.cell), py(gy + grid.cell), grid.cell * scale,
                        grid.cell * scale);
        cairo_fill(cr);
      }
    }
    // Regions, outlined and labelled with their share of the time.
    for (Region region : kAllRegions) {
      const FaceRect& r = regions.regions[size_t(RegionIndex(region))];
      cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
      cairo_set_line_width(cr, 1.2);
      cairo_rectangle(cr, px(r.x1), py(r.y1), (r.x1 - r.x0) * scale, (r.y1 - r.y0) * scale);
      cairo_stroke(cr);
      Text(cr, px(r.x1) + 3, py(r.y1) + 13,
           std::string(RegionCode(region)) + " " +
               Format(100 * shares[size_t(RegionIndex(region))], "%.0f") + "%",
           11);
    }
    double outside = 1.0;
    for (double s : shares) outside -= s;
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    Text(cr, 20, height - 24,
         "share of gaze time in each region; outside the regions (saccades, other): " +
             Format(100 * std::max(0.0, outside), "%.0f") + "%",
         12);
  });
}

Status WriteHeatmap(const LoadedTrack& loaded, const FaceRegions& regions,
                    const std::string& out_path, const std::string& target_id) {
  Result<std::string> bytes = RenderHeatmap(loaded, regions, out_path, target_id);
  if (!bytes.ok()) return bytes.status();
  return WriteFileAtomically(out_path, bytes.value());
}

}  // namespace gazebake::io
