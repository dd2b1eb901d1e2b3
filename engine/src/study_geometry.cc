// Geometry of the heat-exchanger study: the precondition guard on a
// StudyConfig and the default flow regions and voidage areas of
// REPRODUCTION.md.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hxdem/analysis.h"
#include "hxdem/common/bed_formulas.h"
#include "hxdem/study.h"
#include "engine/src/study_internal.h"

namespace hxdem {

const char* EngineVersion() {
#ifdef HXDEM_VERSION
  return "hxdem-engine " HXDEM_VERSION;
#else
  return "hxdem-engine dev";
#endif
}

namespace internal {

double MaxDiameter(const StudyConfig& c) {
  double d = 0.0;
  for (const SizeClass& s : c.sizes) d = std::max(d, s.diameter);
  return d;
}

std::vector<double> TubeColumns(const StudyConfig& c) {
  std::vector<double> xs;
  for (const TubeSpec& t : c.tubes) {
    bool seen = false;
    for (double x : xs) seen |= std::abs(x - t.x) < 1e-3;
    if (!seen) xs.push_back(t.x);
  }
  std::sort(xs.begin(), xs.end());
  return xs;
}

std::optional<Rect> InsideWalls(Rect r, double width) {
  // "No room" up to rounding: 0.15 - 0.07 and 0.08 differ by 1e-17.
  const double min_width = 1e-9 * std::max(1.0, width);
  r.x0 = std::max(r.x0, 0.0);
  r.x1 = std::min(r.x1, width);
  if (!(r.x1 - r.x0 > min_width)) return std::nullopt;
  return r;
}

}  // namespace internal

int64_t FillCount(const StudyConfig& c) {
  bed::MeanSphereVolume mean;
  for (const SizeClass& s : c.sizes) mean.Add(s.diameter, s.number_fraction);
  return bed::FillCount(c.width, c.depth, c.baffle_z0, c.fill_height,
                        bed::TubeAreaBelow(c.tubes, c.fill_height), mean.value());
}

Status CheckStudyConfig(const StudyConfig& c) {
  std::vector<std::string> e;
  auto fmt = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (Status s = c.materials.Validate(); !s.ok()) e.push_back(s.message());
  for (int m : {c.particle_material, c.wall_material}) {
    if (m < 0 || m >= c.materials.size()) {
      e.push_back("material index " + std::to_string(m) + " is out of range");
    }
  }
  double frac = 0.0;
  for (size_t i = 0; i < c.sizes.size(); ++i) {
    const std::string size = "sizes[" + std::to_string(i) + "]";
    if (!(c.sizes[i].diameter > 0)) e.push_back(size + ".diameter must be > 0");
    if (!(c.sizes[i].number_fraction >= 0)) e.push_back(size + ".number_fraction must be >= 0");
    frac += c.sizes[i].number_fraction;
  }
  if (!(frac > 0)) e.push_back("sizes: no size class with a positive number fraction");
  const double d = internal::MaxDiameter(c);
  if (!(c.width > d)) e.push_back("width " + fmt(c.width) + " must exceed the largest diameter " + fmt(d));
  if (!(c.depth > d)) e.push_back("depth " + fmt(c.depth) + " must exceed the largest diameter " + fmt(d));
  if (!(c.height > 0)) e.push_back("height must be > 0");
  if (!(c.fill_height > c.baffle_z0 + d)) e.push_back("fill_height must exceed baffle_z0 + one diameter");
  if (!(c.time_scale > 0)) e.push_back("time_scale must be > 0");
  if (!(c.baffle_speed > 0)) e.push_back("baffle_speed must be > 0");
  if (c.fill_mode == FillMode::kPoured && !(c.pour_speed >= 0 && std::isfinite(c.pour_speed))) {
    e.push_back("pour_speed must be finite and >= 0");
  }
  if (!(c.field_dx > 0 && c.field_dz > 0)) e.push_back("field_dx and field_dz must be > 0");
  for (size_t i = 0; i < c.tubes.size(); ++i) {
    if (!(c.tubes[i].radius > 0)) e.push_back("tubes[" + std::to_string(i) + "].radius must be > 0");
  }
  // An area with no extent would report a mean over a few rounding-sized
  // slivers of spheres: a velocity with no meaning.
  auto check_areas = [&](const std::vector<NamedArea>& areas, const std::string& what) {
    for (size_t i = 0; i < areas.size(); ++i) {
      const std::string area = what + "[" + std::to_string(i) + "] \"" + areas[i].name + "\"";
      if (areas[i].rects.empty()) e.push_back(area + " has no rectangle");
      for (size_t r = 0; r < areas[i].rects.size(); ++r) {
        const Rect& q = areas[i].rects[r];
        if (!(q.x0 < q.x1) || !(q.z0 < q.z1)) {
          e.push_back(area + ".rects[" + std::to_string(r) + "] needs x0 < x1 and z0 < z1, got x [" + fmt(q.x0) +
                      ", " + fmt(q.x1) + "], z [" + fmt(q.z0) + ", " + fmt(q.z1) + "]");
        }
      }
    }
  };
  check_areas(c.regions, "regions");
  check_areas(c.voidage_areas, "voidage_areas");
  if (e.empty()) return Status::Ok();
  std::ostringstream o;
  o << "StudyConfig breaks a precondition of RunStudy (a bug in its caller: the case library's "
       "ValidateCase refuses such cases with field paths and fixes):";
  for (const std::string& line : e) o << "\n  " << line;
  return Status::InvalidArgument(o.str());
}

double SettleSpeedLimit(const StudyConfig& c) {
  return c.settle_max_speed > 0.0 ? c.settle_max_speed : c.settle_speed_fraction * c.baffle_speed * c.time_scale;
}

namespace {

std::string Metres(double v) {
  std::ostringstream o;
  o << v;  // 6 significant digits: 0.9049999999999999 reads 0.905
  return o.str();
}

// The wall a span [x0, x1] reaches past in a bed [0, width], for a note.
std::string WallPast(double x0, double x1, double width) {
  const bool left = x0 < 0.0, right = x1 > width;
  return left && right ? "side walls" : left ? "left wall" : "right wall";
}

}  // namespace

std::vector<NamedArea> DefaultRegions(const StudyConfig& c, double bl, double far, std::vector<std::string>* notes) {
  const double z0 = 0.0, z1 = c.height;
  // A rectangle the layout leaves no room for (a bed so narrow that BL and
  // FAR meet or overlap, FARs that touch, far = 0) is left out, and an area
  // left with no rectangle is not made: a region with no area has no
  // velocity. A FAR about a column nearer a wall than far is cut at the wall.
  // Each of these goes to `notes`, with why, and so does the tubes' part of
  // each rectangle (a FAR's column), which the area measured leaves out.
  auto note = [&](std::string line) {
    if (notes != nullptr) notes->push_back(std::move(line));
  };
  struct Span {
    double x0, x1;
    std::string of;  // for a note: " about the tube column at x = 1.005 m"
  };
  std::vector<NamedArea> out;
  // `why`: why the region has no room, for the note if it is not made.
  auto add = [&](const std::string& name, const std::vector<Span>& spans, const std::string& why) {
    NamedArea a{name, {}};
    for (const Span& span : spans) {
      const std::optional<Rect> r = internal::InsideWalls({span.x0, span.x1, z0, z1}, c.width);
      if (!r) continue;
      if (r->x0 > span.x0 || r->x1 < span.x1) {
        note("region " + name + span.of + " cut at the " + WallPast(span.x0, span.x1, c.width) + ": x " +
             Metres(r->x0) + " to " + Metres(r->x1) + " m instead of " + Metres(span.x0) + " to " +
             Metres(span.x1) + " m");
      }
      // A tube's cross-section inside holds no solids: the area measured
      // (AreaAccumulator) leaves it out, and a note says how much.
      const double area = (r->x1 - r->x0) * (r->z1 - r->z0);
      double inside = 0.0;
      int holding = 0;
      for (const TubeSpec& t : c.tubes) {
        const double part = DiscRectArea(t.x, t.z, t.radius, *r);
        if (part > 1e-12 * area) inside += part, ++holding;
      }
      if (holding > 0) {
        note("region " + name + span.of + ": the rectangle x " + Metres(r->x0) + " to " + Metres(r->x1) +
             " m holds " + Metres(inside) + " m^2 of " + std::to_string(holding) +
             (holding == 1 ? " tube" : " tubes") + ", left out of the area measured (" + Metres(area - inside) +
             " of " + Metres(area) + " m^2)");
      }
      a.rects.push_back(*r);
    }
    if (a.rects.empty()) {
      note("region " + name + " not made: " + why);
    } else {
      out.push_back(std::move(a));
    }
  };
  add("BL", {{0.0, bl, ""}, {c.width - bl, c.width, ""}}, "its width is 0");
  const std::vector<double> cols = internal::TubeColumns(c);
  if (cols.empty()) {
    add("MFR", {{bl, c.width - bl, ""}},
        "no room between the BLs (to x = " + Metres(bl) + " m and from x = " + Metres(c.width - bl) + " m)");
    return out;
  }
  auto column = [&](double x) { return "the tube column at x = " + Metres(x) + " m"; };
  // What bounds a middle region at column x: its FAR's edge (`side` "to" on
  // its right, "from" on its left), or the column itself without FARs.
  auto edge = [&](double x, const std::string& side, double at) {
    const std::string bound = " (" + side + " x = " + Metres(std::clamp(at, 0.0, c.width)) + " m)";
    return far > 0 ? "the FAR about " + column(x) + bound : column(x);
  };
  std::vector<Span> far_spans;
  for (double x : cols) far_spans.push_back({x - far, x + far, " about " + column(x)});
  add("FAR", far_spans, "the FAR half-width is 0");
  const std::string no_room = "no room between ";
  add("MFRL", {{bl, cols.front() - far, ""}},
      no_room + "the left BL (to x = " + Metres(bl) + " m) and " + edge(cols.front(), "from", cols.front() - far));
  for (size_t k = 0; k + 1 < cols.size(); ++k) {
    const std::string name = cols.size() == 2 ? "MFRC" : "MFRC" + std::to_string(k + 1);
    add(name, {{cols[k] + far, cols[k + 1] - far, ""}},
        no_room + edge(cols[k], "to", cols[k] + far) + " and " + edge(cols[k + 1], "from", cols[k + 1] - far));
  }
  add("MFRR", {{cols.back() + far, c.width - bl, ""}},
      no_room + edge(cols.back(), "to", cols.back() + far) + " and the right BL (from x = " +
          Metres(c.width - bl) + " m)");
  return out;
}

std::vector<NamedArea> DefaultVoidageAreas(const StudyConfig& c, std::vector<std::string>* notes) {
  auto note = [&](std::string line) {
    if (notes != nullptr) notes->push_back(std::move(line));
  };
  std::vector<NamedArea> out;
  const double d = internal::MaxDiameter(c);
  double zlow = 1e300;
  for (const TubeSpec& t : c.tubes) zlow = std::min(zlow, t.z);
  auto lowest = [&](const TubeSpec& t) { return std::abs(t.z - zlow) <= 1e-3; };
  auto tube_at = [](const TubeSpec& t) { return "the tube at x = " + Metres(t.x) + " m, z = " + Metres(t.z) + " m"; };
  // Each rectangle is cut where it would count what is not its own, and
  // each cut goes to `notes`:
  //  - at the midpoint between its tube and the next lower tube of the row
  //    (tubes closer than 4 d): past it the neighbour's rectangle counts the
  //    same spheres, and then the neighbour's cross-section;
  //  - at the side walls; one left with no room (a tube against a wall, or
  //    touching its neighbour) is dropped: past a wall no solids can be;
  //  - "below" at the bed's bottom: the bed rests on the baffle, at
  //    baffle_z0 (the outlet z = 0 by default; with an outlet extension the
  //    baffle may start lower, and the bed with it). Below it only the
  //    discharged solids ride on the baffle, out of the exchanger. A tube
  //    standing on the bed's bottom has none.
  // What is left of another tube's cross-section inside a rectangle (a
  // staggered row dipping into it) holds no solids either: the area
  // measured (AreaAccumulator) leaves it out, and a note says so.
  NamedArea below{"below lower tubes", {}}, beside{"beside lower tubes", {}};
  struct Midpoint {
    double x;               // the cut [m]
    const TubeSpec* other;  // the neighbour it is the midpoint to
    bool from;              // the rectangle keeps x >= the cut (else x <= it)
  };
  auto add = [&](NamedArea& a, const Rect& r, const std::string& of, std::optional<Midpoint> mid) {
    const std::string head = "voidage area \"" + a.name + "\": ";
    Rect cut = r;
    if (mid && (mid->from ? mid->x > r.x0 : mid->x < r.x1)) {
      (mid->from ? cut.x0 : cut.x1) = mid->x;
      const double min_width = 1e-9 * std::max(1.0, c.width);
      if (!(cut.x1 - cut.x0 > min_width)) {
        note(head + "none " + of + ": no room between it and " + tube_at(*mid->other));
        return;
      }
      note(head + "the rectangle " + of + " is cut at x = " + Metres(mid->x) + " m, midway to " +
           tube_at(*mid->other) + ": x " + Metres(cut.x0) + " to " + Metres(cut.x1) + " m instead of " +
           Metres(r.x0) + " to " + Metres(r.x1) + " m");
    }
    if (cut.z0 < c.baffle_z0) {
      const double bed = c.baffle_z0;
      if (!(cut.z1 - bed > 1e-9 * std::max(1.0, c.height))) {
        note(head + "none " + of + ": no room between it and the bed's bottom (the baffle at z = " + Metres(bed) +
             " m)");
        return;
      }
      note(head + "the rectangle " + of + " is cut at the bed's bottom (the baffle at z = " + Metres(bed) +
           " m): z " + Metres(bed) + " to " + Metres(cut.z1) + " m instead of " + Metres(cut.z0) + " to " +
           Metres(cut.z1) + " m");
      cut.z0 = bed;
    }
    const std::optional<Rect> in = internal::InsideWalls(cut, c.width);
    if (!in) {
      note(head + "none " + of + ": no room between it and the " + WallPast(cut.x0, cut.x1, c.width));
      return;
    }
    if (in->x0 > cut.x0 || in->x1 < cut.x1) {
      note(head + "the rectangle " + of + " is cut at the " + WallPast(cut.x0, cut.x1, c.width) + ": x " +
           Metres(in->x0) + " to " + Metres(in->x1) + " m instead of " + Metres(cut.x0) + " to " +
           Metres(cut.x1) + " m");
    }
    const double area = (in->x1 - in->x0) * (in->z1 - in->z0);
    for (const TubeSpec& u : c.tubes) {
      const double inside = DiscRectArea(u.x, u.z, u.radius, *in);
      if (inside > 1e-12 * area) {
        note(head + "the rectangle " + of + " holds " + Metres(inside) + " m^2 of " + tube_at(u) +
             ", left out of the area measured (" + Metres(area - inside) + " of " + Metres(area) + " m^2)");
      }
    }
    a.rects.push_back(*in);
  };
  for (const TubeSpec& t : c.tubes) {
    if (!lowest(t)) continue;
    // The nearest lower tubes left and right in the row.
    const TubeSpec *left = nullptr, *right = nullptr;
    for (const TubeSpec& u : c.tubes) {
      if (&u == &t || !lowest(u)) continue;
      if (u.x < t.x && (left == nullptr || u.x > left->x)) left = &u;
      if (u.x > t.x && (right == nullptr || u.x < right->x)) right = &u;
    }
    auto midpoint = [&](const TubeSpec* u) {
      return u == nullptr ? std::nullopt : std::optional<Midpoint>(Midpoint{0.5 * (t.x + u->x), u, u == left});
    };
    const double bottom = t.z - t.radius;
    const std::string tube = tube_at(t);
    add(below, {t.x - t.radius, t.x + t.radius, bottom - 1.5 * d, bottom}, "below " + tube, std::nullopt);
    add(beside, {t.x - t.radius - 2.0 * d, t.x - t.radius, bottom, t.z + t.radius}, "left of " + tube,
        midpoint(left));
    add(beside, {t.x + t.radius, t.x + t.radius + 2.0 * d, bottom, t.z + t.radius}, "right of " + tube,
        midpoint(right));
  }
  for (NamedArea* a : {&below, &beside}) {
    if (!a->rects.empty()) {
      out.push_back(std::move(*a));
    } else {
      note("voidage area \"" + a->name + "\" not made: " +
           (c.tubes.empty() ? std::string("the case has no tubes") : std::string("none of its rectangles has room")));
    }
  }
  // Major flow regions, REPRODUCTION.md's rule scaled to the geometry: the
  // width cut into (tube columns + 1) equal parts, a rectangle 0.4 parts wide
  // centred in each, over 0.2/0.81 to 0.6/0.81 of the exchanger height
  // (paper case: 0.3-0.7, 1.3-1.7, 2.3-2.7 m by 0.2-0.6 m).
  NamedArea major{"major flow regions", {}};
  const size_t parts = internal::TubeColumns(c).size() + 1;
  const double part = c.width / parts;
  for (size_t k = 0; k < parts; ++k) {
    const double mid = (k + 0.5) * part;
    major.rects.push_back({mid - 0.2 * part, mid + 0.2 * part, 0.2 / 0.81 * c.height, 0.6 / 0.81 * c.height});
  }
  out.push_back(major);
  return out;
}

}  // namespace hxdem
