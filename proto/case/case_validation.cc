// ValidateCase: every check except the geometry (case_validation_geometry.cc).
//
// All checks run on the case with defaults applied, and none stops early, so
// one call lists every problem. Comparisons are written so that NaN fails
// none of them; CheckFinite reports non-finite numbers once.
#include <unistd.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include "proto/case/case_estimates_internal.h"
#include "hxdem/common/bed_formulas.h"
#include "proto/case/case_validation_internal.h"
#include "hxdem/case/case_defaults.h"
#include "hxdem/case/tube_layout.h"

namespace hxdem::casefile {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  std::string s = buf;
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string Count(int64_t n) {
  std::string digits = std::to_string(n < 0 ? -n : n);
  std::string out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return n < 0 ? "-" + out : out;
}

void CheckFinite(const google::protobuf::Message& m, const std::string& prefix, ViolationList* out) {
  using google::protobuf::FieldDescriptor;
  const auto* desc = m.GetDescriptor();
  const auto* refl = m.GetReflection();
  for (int f = 0; f < desc->field_count(); ++f) {
    const FieldDescriptor* field = desc->field(f);
    const std::string path = prefix.empty() ? field->json_name() : prefix + "." + field->json_name();
    auto report = [&](const std::string& p, double v) {
      if (!std::isfinite(v)) out->Add(p, "must be a finite number, got " + Num(v) + "; give a real value");
    };
    // proto3 enums are open: a number with no name (e.g. 99) parses and would
    // silently act as some default. Refuse it, naming the accepted values.
    auto report_enum = [&](const std::string& p, int v) {
      const google::protobuf::EnumDescriptor* e = field->enum_type();
      if (e->FindValueByNumber(v) != nullptr) return;
      std::string names;
      for (int k = 0; k < e->value_count(); ++k) {
        if (e->value(k)->number() == 0) continue;  // the UNSPECIFIED placeholder
        names += (names.empty() ? "" : ", ") + e->value(k)->name();
      }
      out->Add(p, std::to_string(v) + " is not a " + e->name() + ": use one of " + names);
    };
    if (field->is_repeated()) {
      const int n = refl->FieldSize(m, field);
      if (n > kMaxListLength) {
        // Checked first and alone: 200,000 entries must cost neither 200,000
        // violations nor the memory the run would allocate per entry.
        out->Add(path, "lists " + Count(n) + " entries; at most " + Count(kMaxListLength) +
                           " are accepted: shorten the list");
        continue;
      }
      for (int i = 0; i < n; ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        if (field->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
          report(p, refl->GetRepeatedDouble(m, field, i));
        } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_ENUM) {
          report_enum(p, refl->GetRepeatedEnumValue(m, field, i));
        } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
          CheckFinite(refl->GetRepeatedMessage(m, field, i), p, out);
        }
      }
    } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
      report(path, refl->GetDouble(m, field));
    } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_ENUM) {
      report_enum(path, refl->GetEnumValue(m, field));
    } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && refl->HasField(m, field)) {
      CheckFinite(refl->GetMessage(m, field), path, out);
    }
  }
}

bool HasOverlongList(const google::protobuf::Message& m) {
  using google::protobuf::FieldDescriptor;
  const auto* desc = m.GetDescriptor();
  const auto* refl = m.GetReflection();
  for (int f = 0; f < desc->field_count(); ++f) {
    const FieldDescriptor* field = desc->field(f);
    if (field->is_repeated()) {
      const int n = refl->FieldSize(m, field);
      if (n > kMaxListLength) return true;
      if (field->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) continue;
      for (int i = 0; i < n; ++i) {
        if (HasOverlongList(refl->GetRepeatedMessage(m, field, i))) return true;
      }
    } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && refl->HasField(m, field) &&
               HasOverlongList(refl->GetMessage(m, field))) {
      return true;
    }
  }
  return false;
}

namespace {

using hxdem::v1::Case;

void CheckMaterial(const hxdem::v1::Material& m, const std::string& path, ViolationList* out) {
  if (m.density() <= 0) {
    out->Add(path + ".density", "the density must be > 0 kg/m^3, got " + Num(m.density()));
  }
  if (m.shear_modulus() <= 0) {
    out->Add(path + ".shearModulus", "the shear modulus must be > 0 Pa, got " + Num(m.shear_modulus()));
  }
  if (!(m.poisson() > -1.0 && m.poisson() < 0.5) && std::isfinite(m.poisson())) {
    out->Add(path + ".poisson", "the Poisson ratio must lie in (-1, 0.5), got " + Num(m.poisson()) +
                                    "; 0.3 is typical of coke and steel");
  }
}

void CheckPair(const hxdem::v1::PairProperties& p, const std::string& path, ViolationList* out) {
  if (p.friction() < 0) {
    out->Add(path + ".friction", "the friction coefficient must be >= 0, got " + Num(p.friction()));
  }
  if (p.rolling_friction() < 0) {
    out->Add(path + ".rollingFriction",
             "the rolling friction coefficient must be >= 0, got " + Num(p.rolling_friction()));
  }
  if (!(p.restitution() > 0 && p.restitution() <= 1) && std::isfinite(p.restitution())) {
    out->Add(path + ".restitution", "the coefficient of restitution must lie in (0, 1], got " +
                                        Num(p.restitution()) + "; the paper uses 0.5");
  }
}

void CheckParticles(const Case& d, ViolationList* out) {
  const auto& p = d.particles();
  if (p.size_case() == hxdem::v1::Particles::kDiameter) {
    if (p.diameter() <= 0) {
      out->Add("particles.diameter", "the particle diameter must be > 0 m, got " + Num(p.diameter()) +
                                         " m; the paper uses 0.04 m");
    }
    return;
  }
  const auto& classes = p.distribution().classes();
  if (classes.empty()) {
    out->Add("particles.distribution.classes",
             "a size distribution needs at least one class {diameter, numberFraction}; "
             "or give particles.diameter for one size");
    return;
  }
  double sum = 0;
  for (int i = 0; i < classes.size(); ++i) {
    const std::string path = "particles.distribution.classes[" + std::to_string(i) + "]";
    if (classes[i].diameter() <= 0) {
      out->Add(path + ".diameter", "the diameter must be > 0 m, got " + Num(classes[i].diameter()));
    }
    if (classes[i].number_fraction() <= 0) {
      out->Add(path + ".numberFraction", "the number fraction must be > 0, got " +
                                             Num(classes[i].number_fraction()) + "; remove unused classes");
    }
    sum += classes[i].number_fraction();
  }
  if (std::isfinite(sum) && std::abs(sum - 1.0) > 1e-6) {
    out->Add("particles.distribution.classes",
             "the number fractions sum to " + Num(sum) + "; they must sum to 1: adjust them");
  }
}

void CheckNumerics(const Case& d, ViolationList* out) {
  if (d.time_scale() < 1) {
    out->Add("timeScale", "the time scale K must be >= 1 (1: no scaling), got " + Num(d.time_scale()) +
                              "; K speeds the baffle up, it cannot slow it down");
  }
  const double scaled = d.baffle().speed() * d.time_scale();
  if (d.time_scale() >= 1 && d.baffle().speed() > 0 && !(scaled <= kMaxScaledBaffleSpeed)) {
    out->Add("timeScale", "timeScale " + Num(d.time_scale()) + " moves the baffle at " + Num(scaled) +
                              " m/s in the simulation (baffle.speed " + Num(d.baffle().speed()) +
                              " m/s x K), above " + Num(kMaxScaledBaffleSpeed) +
                              " m/s: the bed would fall after the baffle instead of flowing densely, "
                              "which time scaling assumes. Use timeScale <= " +
                              Num(kMaxScaledBaffleSpeed / d.baffle().speed()) + " for this baffle speed");
  }
  const auto& n = d.numerics();
  if (n.dt() < 0) {
    out->Add("numerics.dt", "dt must be >= 0 s (0: automatic from dtFraction), got " + Num(n.dt()));
  }
  if (!(n.dt_fraction() > 0 && n.dt_fraction() <= 1) && std::isfinite(n.dt_fraction())) {
    out->Add("numerics.dtFraction", "the fraction of the Rayleigh time must lie in (0, 1], got " +
                                        Num(n.dt_fraction()) + "; 0.1-0.3 is usual");
  }
  const double t_r = RayleighTimeOfCase(d);
  if (n.dt() > 0 && t_r > 0 && n.dt() > t_r && !n.force_dt()) {
    out->Add("numerics.dt", "dt " + Num(n.dt()) + " s exceeds the Rayleigh time " + Num(t_r) +
                                " s, which makes contacts unstable: lower it (0.2 x Rayleigh is usual) "
                                "or set forceDt to true to insist");
  }
  if (n.epsd_damping_ratio() < 0) {
    out->Add("numerics.epsdDampingRatio", "must be >= 0, got " + Num(n.epsd_damping_ratio()));
  }
  if (n.threads() < 0) {
    out->Add("numerics.threads", "must be >= 0 (0: all cores), got " + std::to_string(n.threads()));
  }
  if (n.replicas() < 1 || n.replicas() > kMaxReplicas) {
    out->Add("numerics.replicas", "must lie in [1, " + std::to_string(kMaxReplicas) + "] (1: one run), got " +
                                      std::to_string(n.replicas()) +
                                      "; for more runs, submit several jobs or a sweep over numerics.seed");
  } else if (n.seed() > UINT64_MAX - static_cast<uint64_t>(n.replicas() - 1)) {
    out->Add("numerics.seed", "seed " + std::to_string(n.seed()) + " + " + std::to_string(n.replicas() - 1) +
                                  " (the last replica's seed) does not fit in 64 bits: choose a smaller seed");
  }

  const auto& s = d.settle();
  if (s.ke_per_particle() <= 0) {
    out->Add("settle.kePerParticle", "must be > 0 J, got " + Num(s.ke_per_particle()));
  }
  if (s.has_max_speed() && s.max_speed() <= 0) {
    out->Add("settle.maxSpeed", "must be > 0 m/s (or absent: speedFraction applies), got " + Num(s.max_speed()));
  }
  if (s.speed_fraction() <= 0) {
    out->Add("settle.speedFraction", "must be > 0, got " + Num(s.speed_fraction()));
  }
  if (s.max_time() <= 0) {
    out->Add("settle.maxTime", "must be > 0 s (simulated), got " + Num(s.max_time()));
  }
  if (s.check_interval() <= 0) {
    out->Add("settle.checkInterval", "must be > 0 s, got " + Num(s.check_interval()));
  } else if (s.max_time() > 0 && s.check_interval() > s.max_time()) {
    out->Add("settle.checkInterval", "the check interval " + Num(s.check_interval()) +
                                         " s is longer than settle.maxTime " + Num(s.max_time()) +
                                         " s: no check would run; shorten it");
  }

  const double t_max = d.stop().max_physical_time();
  if (t_max <= 0) {
    out->Add("stop.maxPhysicalTime", "must be > 0 s, got " + Num(t_max));
  }
  if (d.output().sample_interval() <= 0) {
    out->Add("output.sampleInterval", "must be > 0 s (physical), got " + Num(d.output().sample_interval()));
  }
  for (int i = 0; i < d.output().pattern_times_size(); ++i) {
    const double t = d.output().pattern_times(i);
    if (t < 0 || (t_max > 0 && t > t_max)) {
      out->Add("output.patternTimes[" + std::to_string(i) + "]",
               "the snapshot time " + Num(t) + " s lies outside the discharge [0, " + Num(t_max) +
                   "] s (stop.maxPhysicalTime): remove it or raise the stop time");
    }
  }
}

// `width` 0: unknown (its own violation), the walls are not checked.
// `bed_bottom`: where the bed rests when the discharge starts, baffle.z0.
void CheckAreas(const google::protobuf::RepeatedPtrField<hxdem::v1::NamedArea>& areas, double width,
                double bed_bottom, const std::vector<PlacedTube>& tubes, const std::string& path,
                ViolationList* out) {
  std::set<std::string> names;
  for (int i = 0; i < areas.size(); ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    const auto& a = areas[i];
    if (a.name().empty()) {
      out->Add(p + ".name", "every area needs a name (it labels the result)");
    } else if (!names.insert(a.name()).second) {
      out->Add(p + ".name", "the name \"" + a.name() + "\" is used twice: names must be unique");
    }
    if (a.rects().empty()) out->Add(p + ".rects", "an area needs at least one rectangle");
    for (int r = 0; r < a.rects_size(); ++r) {
      const auto& rect = a.rects(r);
      if (!(rect.x0() < rect.x1()) || !(rect.z0() < rect.z1())) {
        // A rectangle with no area would report a mean over nothing: say
        // which area, and what to change.
        std::string fix;
        if (rect.x0() > rect.x1() || rect.z0() > rect.z1()) {
          fix = rect.x0() > rect.x1() ? "swap x0 and x1" : "swap z0 and z1";
          if (rect.x0() > rect.x1() && rect.z0() > rect.z1()) fix += " and z0 and z1";
        } else {
          fix = "give it a width and a height";
        }
        out->Add(p + ".rects[" + std::to_string(r) + "]",
                 "\"" + a.name() + "\": a rectangle needs x0 < x1 and z0 < z1 [m], got x [" + Num(rect.x0()) +
                     ", " + Num(rect.x1()) + "], z [" + Num(rect.z0()) + ", " + Num(rect.z1()) +
                     "], which encloses no area: " + fix + ", or remove the rectangle");
      }
      // Past a side wall no solids can be: a rectangle reaching there would
      // not measure what its bounds say. Refused rather than cut, so that
      // the area measured is the one written (a cut at the wall is one
      // edit away, and the message gives it). 1e-9 of the width: rounding.
      const double slack = 1e-9 * std::max(1.0, width);
      const bool left = rect.x0() < -slack, right = width > 0 && rect.x1() > width + slack;
      if (left || right) {
        std::string fix;
        if (left) fix = "x0 >= 0";
        if (right) fix += std::string(left ? " and " : "") + "x1 <= " + Num(width);
        out->Add(p + ".rects[" + std::to_string(r) + "]",
                 "\"" + a.name() + "\": the rectangle x [" + Num(rect.x0()) + ", " + Num(rect.x1()) +
                     "] m reaches past the " + (left && right ? "side walls" : left ? "left wall" : "right wall") +
                     " of the exchanger [0, " + Num(width) + "] m, where no solids can be: set " + fix +
                     " (cut it at the wall)");
      }
      // Below the bed's bottom lie only the solids already discharged, riding
      // on the baffle out of the exchanger: a rectangle wholly there measures
      // none of the bed. (One that reaches below is kept: the part below
      // fills as the baffle moves down.)
      if (rect.z0() < rect.z1() && rect.z1() <= bed_bottom + 1e-9) {
        out->Add(p + ".rects[" + std::to_string(r) + "]",
                 "\"" + a.name() + "\": the rectangle z [" + Num(rect.z0()) + ", " + Num(rect.z1()) +
                     "] m lies wholly below the bed, which rests on the baffle at z=" + Num(bed_bottom) +
                     " m (baffle.z0): below it only discharged solids pass; move it up to z1 > " +
                     Num(bed_bottom) + ", or remove the rectangle");
      }
      // Inside a tube no solids can be either: a rectangle wholly inside one
      // (all four corners: the disc is convex) would measure nothing. One
      // that only reaches into a tube is kept: the area measured leaves the
      // tube's cross-section out (AreaAccumulator).
      for (const PlacedTube& t : tubes) {
        auto in = [&](double x, double z) {
          return (x - t.x) * (x - t.x) + (z - t.z) * (z - t.z) <= t.radius * t.radius;
        };
        if (t.radius > 0 && rect.x0() < rect.x1() && rect.z0() < rect.z1() && in(rect.x0(), rect.z0()) &&
            in(rect.x0(), rect.z1()) && in(rect.x1(), rect.z0()) && in(rect.x1(), rect.z1())) {
          out->Add(p + ".rects[" + std::to_string(r) + "]",
                   "\"" + a.name() + "\": the rectangle x [" + Num(rect.x0()) + ", " + Num(rect.x1()) + "], z [" +
                       Num(rect.z0()) + ", " + Num(rect.z1()) + "] m lies wholly inside " + t.name +
                       " (centre x=" + Num(t.x) + ", z=" + Num(t.z) + " m, radius " + Num(t.radius) +
                       " m), where no solids can be: move it outside the tube (beside it: x0 >= " +
                       Num(t.x + t.radius) + " or x1 <= " + Num(t.x - t.radius) + "), or remove the rectangle");
          break;
        }
      }
      // Two rectangles of one area that overlap count the spheres there
      // twice (and the area twice): the mean would weigh that part double.
      for (int q = 0; q < r; ++q) {
        const auto& o = a.rects(q);
        const double ox0 = std::max(rect.x0(), o.x0()), ox1 = std::min(rect.x1(), o.x1());
        const double oz0 = std::max(rect.z0(), o.z0()), oz1 = std::min(rect.z1(), o.z1());
        if (ox0 < ox1 - slack && oz0 < oz1 - slack) {
          out->Add(p + ".rects[" + std::to_string(r) + "]",
                   "\"" + a.name() + "\": the rectangle overlaps rects[" + std::to_string(q) + "] over x [" +
                       Num(ox0) + ", " + Num(ox1) + "], z [" + Num(oz0) + ", " + Num(oz1) +
                       "] m, which the area would count twice: cut one of them at the other's edge");
          break;
        }
      }
    }
  }
}

void CheckAnalysis(const Case& d, ViolationList* out) {
  const auto& a = d.analysis();
  const double width = d.exchanger().width();
  const auto& edges = a.rt_bin_edges();
  if (edges.size() == 1) {
    out->Add("analysis.rtBinEdges", "one edge makes no bin: give at least 2 edges, or none (automatic)");
  }
  for (int i = 0; i < edges.size(); ++i) {
    const std::string p = "analysis.rtBinEdges[" + std::to_string(i) + "]";
    if (i > 0 && !(edges[i] > edges[i - 1])) {
      out->Add(p, "the edges must increase strictly: " + Num(edges[i]) + " m follows " +
                      Num(edges[i - 1]) + " m");
    }
    if (edges[i] < 0 || (width > 0 && edges[i] > width)) {
      out->Add(p, "the edge x=" + Num(edges[i]) + " m lies outside the exchanger [0, " + Num(width) + "] m");
    }
  }
  if (!a.rt_bin_labels().empty() && a.rt_bin_labels_size() != std::max(edges.size() - 1, 0)) {
    out->Add("analysis.rtBinLabels", "give one label per bin: " + std::to_string(edges.size()) +
                                         " edges make " + std::to_string(std::max(edges.size() - 1, 0)) +
                                         " bins, but there are " +
                                         std::to_string(a.rt_bin_labels_size()) + " labels");
  }
  if (a.field_dx() <= 0) out->Add("analysis.fieldDx", "must be > 0 m, got " + Num(a.field_dx()));
  if (a.field_dz() <= 0) out->Add("analysis.fieldDz", "must be > 0 m, got " + Num(a.field_dz()));
  if (a.field_z1() != 0 && !(a.field_z1() > a.field_z0())) {
    out->Add("analysis.fieldZ1", "the grid top " + Num(a.field_z1()) + " m must lie above fieldZ0 " +
                                     Num(a.field_z0()) + " m (or be 0: the exchanger height)");
  }

  const std::vector<PlacedTube> tubes = PlaceTubes(d);
  CheckAreas(a.regions(), width, d.baffle().z0(), tubes, "analysis.regions", out);
  if (!a.regions().empty()) {
    if (a.has_boundary_layer_width()) {
      out->Add("analysis.boundaryLayerWidth",
               "applies to the default regions only, but explicit regions are given: remove one");
    }
    if (a.has_far_half_width()) {
      out->Add("analysis.farHalfWidth",
               "applies to the default regions only, but explicit regions are given: remove one");
    }
  } else {
    if (a.boundary_layer_width() <= 0 || (width > 0 && 2 * a.boundary_layer_width() >= width)) {
      out->Add("analysis.boundaryLayerWidth", "must be > 0 m and below half the width, got " +
                                                  Num(a.boundary_layer_width()) + " m");
    }
    if (a.far_half_width() < 0) {
      out->Add("analysis.farHalfWidth", "must be >= 0 m, got " + Num(a.far_half_width()));
    }
  }
  CheckAreas(a.voidage_areas(), width, d.baffle().z0(), tubes, "analysis.voidageAreas", out);

  if (!(a.slow_cell_threshold() > 0 && a.slow_cell_threshold() < 1) &&
      std::isfinite(a.slow_cell_threshold())) {
    out->Add("analysis.slowCellThreshold", "must lie in (0, 1), got " + Num(a.slow_cell_threshold()));
  }
  const double s = a.average_start_fraction(), e = a.average_end_fraction();
  if (std::isfinite(s) && std::isfinite(e) && !(s >= 0 && s < e && e <= 1)) {
    out->Add("analysis.averageStartFraction",
             "the averaging window needs 0 <= averageStartFraction < averageEndFraction <= 1, got [" +
                 Num(s) + ", " + Num(e) + "]");
  }
  const double margin = a.surface_margin(), head_room = d.exchanger().fill_height() - d.exchanger().height();
  if (std::isfinite(margin) && margin < 0) {
    out->Add("analysis.surfaceMargin", "must be >= 0 m, got " + Num(margin));
  } else if (std::isfinite(margin) && head_room > 0 && margin >= head_room) {
    out->Add("analysis.surfaceMargin",
             "the bed surface must stand this far above the inlet for averages to be taken, but the fill "
             "reaches only " + Num(head_room) + " m above it (exchanger.fillHeight - exchanger.height), so no "
             "sample would be averaged: lower the margin below " + Num(head_room) + " m or raise fillHeight; got " +
                 Num(margin) + " m");
  }
  if (a.tracked_trajectories() > kMaxListLength) {
    out->Add("analysis.trackedTrajectories", "asks for " + Count(a.tracked_trajectories()) +
                                                 " recorded paths; at most " + Count(kMaxListLength) +
                                                 " are accepted (each is kept for the whole discharge)");
  }
  if (a.tracked_trajectories() < 0) {
    out->Add("analysis.trackedTrajectories", "must be >= 0, got " + std::to_string(a.tracked_trajectories()));
  }
}

}  // namespace

int64_t DefaultMaxJobMemory() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return int64_t{8} << 30;  // unknown: 8 GiB
  return static_cast<int64_t>(pages) * page / 2;
}

namespace {

// "3 replicas of: " for a case of 3 replicas, "" for one run.
std::string ReplicaWords(const Case& d) {
  const int n = d.numerics().replicas();
  return n > 1 ? std::to_string(n) + " replicas of: " : "";
}

void CheckLimits(const Case& d, const Limits& limits, ViolationList* out) {
  const int64_t memory_limit = limits.max_job_memory > 0 ? limits.max_job_memory : DefaultMaxJobMemory();
  const MemoryEstimate memory = EstimatePeakMemory(d);
  if (memory.bytes > memory_limit) {
    out->Add(memory.driver, "the run would need about " + Count(memory.bytes >> 20) + " MiB at its peak, most of it for " +
                                memory.driver + "; the limit is " + Count(memory_limit >> 20) +
                                " MiB: coarsen or shorten what drives it, or raise hxdemd --max-job-memory");
  }
  const int64_t particles = EstimateParticleCount(d);
  if (particles > limits.max_particles) {
    out->Add("exchanger", "would make about " + Count(particles) + " particles; the limit is " +
                              Count(limits.max_particles) +
                              ": reduce width/depth/fill height or raise --max-particles");
  }
  const int64_t steps = EstimateStepCount(d);
  if (steps > limits.max_steps) {
    const double fill = ExpectedFillTime(d);
    out->Add("timeScale", "would take about " + Count(steps) + " time steps (" + ReplicaWords(d) +
                              (fill > 0 ? "pour about " + Num(fill) + " s + " : std::string()) + "settle up to " +
                              Num(d.settle().max_time()) + " s + discharge about " +
                              Num(ExpectedDischargeTime(d)) + " s simulated, dt " +
                              Num(TimeStepOfCase(d)) + " s); the limit is " + Count(limits.max_steps) +
                              ": raise timeScale, shorten settle.maxTime or stop.maxPhysicalTime, " +
                              (d.numerics().replicas() > 1 ? "run fewer numerics.replicas, " : "") +
                              "or raise --max-steps");
  }
}

}  // namespace

std::vector<Violation> ValidateCase(const hxdem::v1::Case& c, const Limits& limits) {
  ViolationList out;
  CheckFinite(c, "", &out);
  // An over-long list stops validation here: the checks below go through
  // lists entry by entry, and the case is refused anyway.
  if (HasOverlongList(c)) return out.Take();
  const Case d = WithDefaults(c);
  CheckMaterial(d.materials().particle(), "materials.particle", &out);
  CheckMaterial(d.materials().wall(), "materials.wall", &out);
  CheckPair(d.materials().particle_particle(), "materials.particleParticle", &out);
  CheckPair(d.materials().particle_wall(), "materials.particleWall", &out);
  CheckParticles(d, &out);
  CheckGeometry(d, &out);
  CheckNumerics(d, &out);
  CheckAnalysis(d, &out);
  CheckLimits(d, limits, &out);
  // The step estimate assumes the tracers leave in about 1.25 H / v; the run
  // may last until stop.maxPhysicalTime if they do not. A limit the user set
  // must itself fit the step limit (the default 4000 s is judged by the
  // estimate above), or a case with maxPhysicalTime = 1e15 would pass.
  if (c.stop().has_max_physical_time() && std::isfinite(d.stop().max_physical_time()) &&
      d.time_scale() >= 1) {
    const int64_t worst = AllReplicas(
        d, bed::StepEstimate(ExpectedFillTime(d) + std::max(d.settle().max_time(), 0.0) +
                                 d.stop().max_physical_time() / d.time_scale(),
                             TimeStepOfCase(d)));
    if (worst > limits.max_steps || worst == 0) {
      out.Add("stop.maxPhysicalTime",
              "a discharge that runs to " + Num(d.stop().max_physical_time()) + " s physical would take about " +
                  (worst == 0 ? std::string("more than 9e18") : Count(worst)) + " time steps at timeScale " +
                  Num(d.time_scale()) + " (dt " + Num(TimeStepOfCase(d)) + " s" +
                  (d.numerics().replicas() > 1 ? ", " + std::to_string(d.numerics().replicas()) + " replicas" : "") +
                  "); the limit is " +
                  Count(limits.max_steps) + ": lower stop.maxPhysicalTime, raise timeScale, or raise --max-steps");
    }
  }
  return out.Take();
}

}  // namespace hxdem::casefile
