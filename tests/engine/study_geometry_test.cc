// The study's geometry helpers (study_geometry.cc): the default flow regions
// and voidage areas of REPRODUCTION.md on the paper's reference geometry, and
// CheckStudyConfig, the engine's precondition guard.
//
// Paper geometry (REPRODUCTION.md, SI units): width 3.0 m, height 0.81 m,
// tube columns at x = 1.005 and 1.995 m, rows at z = 0.135, 0.405, 0.675 m,
// tube radius 0.06 m, particle diameter 0.04 m.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hxdem/analysis.h"
#include "hxdem/study.h"

namespace hxdem {
namespace {

constexpr double kTol = 1e-12;  // [m]: the definitions are sums of the inputs

StudyConfig PaperGeometry() {
  StudyConfig c;
  c.width = 3.0;
  c.height = 0.81;
  c.sizes = {SizeClass{0.04, 1.0}};
  for (double x : {1.005, 1.995}) {
    for (double z : {0.135, 0.405, 0.675}) c.tubes.push_back({x, z, 0.06});
  }
  return c;
}

const NamedArea* Find(const std::vector<NamedArea>& areas, const std::string& name) {
  for (const NamedArea& a : areas) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

void ExpectRect(const Rect& r, double x0, double x1, double z0, double z1) {
  EXPECT_NEAR(r.x0, x0, kTol);
  EXPECT_NEAR(r.x1, x1, kTol);
  EXPECT_NEAR(r.z0, z0, kTol);
  EXPECT_NEAR(r.z1, z1, kTol);
}

// True if some rectangle of `a` equals the given one (order-free).
bool HasRect(const NamedArea& a, double x0, double x1, double z0, double z1, double tol = kTol) {
  for (const Rect& r : a.rects) {
    if (std::abs(r.x0 - x0) < tol && std::abs(r.x1 - x1) < tol && std::abs(r.z0 - z0) < tol &&
        std::abs(r.z1 - z1) < tol) {
      return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------
// DefaultRegions

TEST(DefaultRegionsTest, PaperGeometryMatchesReproduction) {
  const std::vector<NamedArea> regions = DefaultRegions(PaperGeometry(), 0.08, 0.10);
  ASSERT_EQ(regions.size(), 5u) << "BL, FAR, MFRL, MFRC, MFRR";

  const NamedArea* bl = Find(regions, "BL");
  ASSERT_NE(bl, nullptr);
  ASSERT_EQ(bl->rects.size(), 2u);
  ExpectRect(bl->rects[0], 0.0, 0.08, 0.0, 0.81);
  ExpectRect(bl->rects[1], 2.92, 3.0, 0.0, 0.81);

  const NamedArea* far = Find(regions, "FAR");
  ASSERT_NE(far, nullptr);
  ASSERT_EQ(far->rects.size(), 2u) << "one per tube column, not per tube";
  ExpectRect(far->rects[0], 0.905, 1.105, 0.0, 0.81);
  ExpectRect(far->rects[1], 1.895, 2.095, 0.0, 0.81);

  const NamedArea* mfrc = Find(regions, "MFRC");
  ASSERT_NE(mfrc, nullptr);
  ASSERT_EQ(mfrc->rects.size(), 1u);
  ExpectRect(mfrc->rects[0], 1.105, 1.895, 0.0, 0.81);

  const NamedArea* mfrl = Find(regions, "MFRL");
  ASSERT_NE(mfrl, nullptr);
  ASSERT_EQ(mfrl->rects.size(), 1u);
  ExpectRect(mfrl->rects[0], 0.08, 0.905, 0.0, 0.81);

  const NamedArea* mfrr = Find(regions, "MFRR");
  ASSERT_NE(mfrr, nullptr);
  ASSERT_EQ(mfrr->rects.size(), 1u);
  ExpectRect(mfrr->rects[0], 2.095, 2.92, 0.0, 0.81);

  // REPRODUCTION.md: MFRC : MFRL width = 0.96.
  EXPECT_NEAR((mfrc->rects[0].x1 - mfrc->rects[0].x0) / (mfrl->rects[0].x1 - mfrl->rects[0].x0), 0.96, 0.005);
}

TEST(DefaultRegionsTest, RegionsTileTheWidthWithoutOverlap) {
  const StudyConfig c = PaperGeometry();
  double covered = 0.0;
  for (const NamedArea& a : DefaultRegions(c, 0.08, 0.10)) {
    for (const Rect& r : a.rects) {
      EXPECT_LT(r.x0, r.x1) << a.name;
      covered += r.x1 - r.x0;
    }
  }
  EXPECT_NEAR(covered, c.width, kTol);
}

TEST(DefaultRegionsTest, TubeOrderAndColumnsAreFoundFromTubes) {
  // Tubes listed right column first, one of them 0.5 mm off the column line:
  // still two columns, sorted by x.
  StudyConfig c = PaperGeometry();
  c.tubes = {{1.995, 0.135, 0.06}, {1.0055, 0.405, 0.06}, {1.005, 0.135, 0.06}};
  const std::vector<NamedArea> regions = DefaultRegions(c, 0.08, 0.10);
  const NamedArea* far = Find(regions, "FAR");
  ASSERT_NE(far, nullptr);
  ASSERT_EQ(far->rects.size(), 2u);
  EXPECT_LT(far->rects[0].x0, far->rects[1].x0);
  EXPECT_NEAR(far->rects[1].x0, 1.895, kTol);
}

TEST(DefaultRegionsTest, NoTubesGivesBoundaryLayersAndOneMajorRegion) {
  StudyConfig c = PaperGeometry();
  c.tubes.clear();
  const std::vector<NamedArea> regions = DefaultRegions(c, 0.08, 0.10);
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_EQ(regions[0].name, "BL");
  ASSERT_EQ(regions[1].rects.size(), 1u);
  ExpectRect(regions[1].rects[0], 0.08, 2.92, 0.0, 0.81);
}

TEST(DefaultRegionsTest, ThreeColumnsNumberTheCentreRegions) {
  StudyConfig c = PaperGeometry();
  c.tubes = {{0.75, 0.3, 0.06}, {1.5, 0.3, 0.06}, {2.25, 0.3, 0.06}};
  const std::vector<NamedArea> regions = DefaultRegions(c, 0.08, 0.10);
  const NamedArea* c1 = Find(regions, "MFRC1");
  const NamedArea* c2 = Find(regions, "MFRC2");
  ASSERT_NE(c1, nullptr);
  ASSERT_NE(c2, nullptr);
  ExpectRect(c1->rects[0], 0.85, 1.4, 0.0, 0.81);
  ExpectRect(c2->rects[0], 1.6, 2.15, 0.0, 0.81);
  EXPECT_EQ(Find(regions, "MFRC"), nullptr);
}

// The tiny bed of the service tests (tests/server/server_test_support.h):
// width 0.3 m, one tube of radius 0.03 m at x = 0.15 m, d = 0.04 m, so the
// case defaults BL = 2 d = 0.08 m and FAR = r + d = 0.07 m meet at x = 0.08
// and 0.22 m. MFRL and MFRR have no room (their spans, 0.08 to 0.15 - 0.07,
// are a rounding error wide, negative here): they are not made, instead of
// reporting a velocity from slivers of spheres.
StudyConfig NarrowBed() {
  StudyConfig c;
  c.width = 0.3;
  c.height = 0.2;
  c.sizes = {SizeClass{0.04, 1.0}};
  c.tubes = {{0.15, 0.1, 0.03}};
  return c;
}

TEST(DefaultRegionsTest, ANarrowBedMakesNoRegionWithoutRoom) {
  const StudyConfig c = NarrowBed();
  const std::vector<NamedArea> regions = DefaultRegions(c, 0.08, 0.07);
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_EQ(regions[0].name, "BL");
  EXPECT_EQ(regions[1].name, "FAR");
  EXPECT_EQ(Find(regions, "MFRL"), nullptr);
  EXPECT_EQ(Find(regions, "MFRR"), nullptr);
  double covered = 0.0;
  for (const NamedArea& a : regions) {
    for (const Rect& r : a.rects) {
      EXPECT_GT(r.x1 - r.x0, 1e-3) << a.name;
      covered += r.x1 - r.x0;
    }
  }
  EXPECT_NEAR(covered, c.width, kTol);  // BL and FAR still tile the bed
  EXPECT_TRUE(CheckStudyConfig([&] {
                StudyConfig s = c;
                s.regions = regions;
                return s;
              }())
                  .ok());
}

TEST(DefaultRegionsTest, ANarrowerFarLeavesTheSideRegions) {
  // FAR = 0.05 m leaves 0.02 m either side: MFRL 0.08-0.10, MFRR 0.20-0.22 m.
  const std::vector<NamedArea> regions = DefaultRegions(NarrowBed(), 0.08, 0.05);
  ASSERT_EQ(regions.size(), 4u);
  ASSERT_NE(Find(regions, "MFRL"), nullptr);
  ASSERT_NE(Find(regions, "MFRR"), nullptr);
  ExpectRect(Find(regions, "MFRL")->rects[0], 0.08, 0.10, 0.0, 0.2);
  ExpectRect(Find(regions, "MFRR")->rects[0], 0.20, 0.22, 0.0, 0.2);
}

TEST(DefaultRegionsTest, OverlappingFarsLeaveOutTheCentreAndZeroFarIsNone) {
  // Columns 0.15 m apart with FAR = 0.1 m: the FARs overlap, no MFRC.
  StudyConfig c = PaperGeometry();
  c.tubes = {{1.425, 0.3, 0.06}, {1.575, 0.3, 0.06}};
  const std::vector<NamedArea> overlapping = DefaultRegions(c, 0.08, 0.10);
  EXPECT_EQ(Find(overlapping, "MFRC"), nullptr);
  EXPECT_NE(Find(overlapping, "MFRL"), nullptr);
  EXPECT_NE(Find(overlapping, "MFRR"), nullptr);
  // farHalfWidth 0 (allowed by the case library): no FAR at all.
  const std::vector<NamedArea> no_far = DefaultRegions(PaperGeometry(), 0.08, 0.0);
  EXPECT_EQ(Find(no_far, "FAR"), nullptr);
  EXPECT_NE(Find(no_far, "MFRC"), nullptr);
}

// ---------------------------------------------------------------------------
// DefaultVoidageAreas

TEST(DefaultVoidageAreasTest, BelowAndBesideTheLowerTubes) {
  const std::vector<NamedArea> areas = DefaultVoidageAreas(PaperGeometry());
  const NamedArea* below = Find(areas, "below lower tubes");
  ASSERT_NE(below, nullptr);
  ASSERT_EQ(below->rects.size(), 2u) << "areas 3-4: one under each lower tube, none under the others";
  for (double xc : {1.005, 1.995}) {
    SCOPED_TRACE("tube at x = " + std::to_string(xc));
    // |x - xc| < 0.06 m, 0.015 < z < 0.075 m.
    EXPECT_TRUE(HasRect(*below, xc - 0.06, xc + 0.06, 0.015, 0.075));
  }
  const NamedArea* beside = Find(areas, "beside lower tubes");
  ASSERT_NE(beside, nullptr);
  ASSERT_EQ(beside->rects.size(), 4u) << "areas 1-2: both sides of each lower tube";
  for (double xc : {1.005, 1.995}) {
    SCOPED_TRACE("tube at x = " + std::to_string(xc));
    // 0.06 < |x - xc| < 0.14 m, 0.075 < z < 0.195 m.
    EXPECT_TRUE(HasRect(*beside, xc - 0.14, xc - 0.06, 0.075, 0.195));
    EXPECT_TRUE(HasRect(*beside, xc + 0.06, xc + 0.14, 0.075, 0.195));
  }
}

// REPRODUCTION.md: major-flow voidage area 0.3 < x < 0.7, 1.3 < x < 1.7,
// 2.3 < x < 2.7 m; 0.2 < z < 0.6 m. The engine derives it as the middle 40 %
// of each span between walls and columns and 0.25..0.75 of the height, which
// lands within 4 mm of those numbers (0.3015-0.7035, 1.302-1.698,
// 2.2965-2.6985; z 0.2025-0.6075).
TEST(DefaultVoidageAreasTest, MajorFlowAreaNearReproduction) {
  const std::vector<NamedArea> areas = DefaultVoidageAreas(PaperGeometry());
  const NamedArea* major = Find(areas, "major flow regions");
  ASSERT_NE(major, nullptr);
  ASSERT_EQ(major->rects.size(), 3u);
  EXPECT_TRUE(HasRect(*major, 0.3, 0.7, 0.2, 0.6, 0.008));
  EXPECT_TRUE(HasRect(*major, 1.3, 1.7, 0.2, 0.6, 0.008));
  EXPECT_TRUE(HasRect(*major, 2.3, 2.7, 0.2, 0.6, 0.008));
}

// REPRODUCTION.md's rectangles exactly (the default rule reproduces them for
// the paper geometry; an earlier rule was off by up to 7.5 mm).
TEST(DefaultVoidageAreasTest, MajorFlowAreaExactlyAsReproduction) {
  const std::vector<NamedArea> areas = DefaultVoidageAreas(PaperGeometry());
  const NamedArea* major = Find(areas, "major flow regions");
  ASSERT_NE(major, nullptr);
  EXPECT_TRUE(HasRect(*major, 0.3, 0.7, 0.2, 0.6, 1e-9));
  EXPECT_TRUE(HasRect(*major, 1.3, 1.7, 0.2, 0.6, 1e-9));
  EXPECT_TRUE(HasRect(*major, 2.3, 2.7, 0.2, 0.6, 1e-9));
}

TEST(DefaultVoidageAreasTest, NoTubesGivesOnlyTheMajorFlowArea) {
  StudyConfig c = PaperGeometry();
  c.tubes.clear();
  const std::vector<NamedArea> areas = DefaultVoidageAreas(c);
  ASSERT_EQ(areas.size(), 1u);
  EXPECT_EQ(areas[0].name, "major flow regions");
  ASSERT_EQ(areas[0].rects.size(), 1u);
  ExpectRect(areas[0].rects[0], 0.9, 2.1, 0.2, 0.6);  // paper height 0.81 m
}

// A bed 0.6 m wide, d = 0.04 m, one lower tube of radius 0.06 m at z =
// 0.135 m standing 0.10 m from the left wall: the area left of it, 2 d =
// 0.08 m wide from the tube's side x = 0.04 m, would reach to x = -0.04 m.
// It is cut at the wall (0 < x < 0.04 m), so the area is the bed's own:
// 0.04 x 0.12 + 0.08 x 0.12 = 0.0144 m^2 beside, 0.12 x 0.06 m^2 below.
StudyConfig TubeNearTheLeftWall(double x) {
  StudyConfig c;
  c.width = 0.6;
  c.height = 0.81;
  c.sizes = {SizeClass{0.04, 1.0}};
  c.tubes = {{x, 0.135, 0.06}, {x, 0.405, 0.06}};
  return c;
}

double AreaOf(const NamedArea& a) {
  double s = 0.0;
  for (const Rect& r : a.rects) s += (r.x1 - r.x0) * (r.z1 - r.z0);
  return s;
}

TEST(DefaultVoidageAreasTest, AnAreaBesideATubeNearAWallIsCutAtTheWall) {
  const StudyConfig c = TubeNearTheLeftWall(0.10);
  const std::vector<NamedArea> areas = DefaultVoidageAreas(c);
  const NamedArea* beside = Find(areas, "beside lower tubes");
  ASSERT_NE(beside, nullptr);
  ASSERT_EQ(beside->rects.size(), 2u);
  ExpectRect(beside->rects[0], 0.0, 0.04, 0.075, 0.195);
  ExpectRect(beside->rects[1], 0.16, 0.24, 0.075, 0.195);
  EXPECT_NEAR(AreaOf(*beside), 0.0144, kTol);
  const NamedArea* below = Find(areas, "below lower tubes");
  ASSERT_NE(below, nullptr);
  EXPECT_NEAR(AreaOf(*below), 0.12 * 0.06, kTol);
  for (const NamedArea& a : areas) {
    for (const Rect& r : a.rects) {
      EXPECT_GE(r.x0, 0.0) << a.name;
      EXPECT_LE(r.x1, c.width) << a.name;
    }
  }
}

TEST(DefaultVoidageAreasTest, ATubeAgainstAWallHasNoAreaOnThatSide) {
  // The tube touches the wall (x = r): nothing lies left of it, and the
  // rectangle there is dropped rather than kept with no width.
  const std::vector<NamedArea> areas = DefaultVoidageAreas(TubeNearTheLeftWall(0.06));
  const NamedArea* beside = Find(areas, "beside lower tubes");
  ASSERT_NE(beside, nullptr);
  ASSERT_EQ(beside->rects.size(), 1u);
  ExpectRect(beside->rects[0], 0.12, 0.20, 0.075, 0.195);
  // Mirrored at the right wall.
  const std::vector<NamedArea> right = DefaultVoidageAreas(TubeNearTheLeftWall(0.54));
  ASSERT_NE(Find(right, "beside lower tubes"), nullptr);
  ASSERT_EQ(Find(right, "beside lower tubes")->rects.size(), 1u);
  ExpectRect(Find(right, "beside lower tubes")->rects[0], 0.40, 0.48, 0.075, 0.195);
}

// Two lower tubes 0.2 m apart (gap 0.08 m, under 4 d = 0.16 m): the
// rectangle right of the first and the one left of the second, 2 d wide
// each, would share x 0.46-0.54 m and count its spheres twice. Both stop at
// the midpoint x = 0.5 m, and the area is the gap's, once.
StudyConfig TwoCloseLowerTubes(double x2) {
  StudyConfig c;
  c.width = 1.0;
  c.height = 0.81;
  c.sizes = {SizeClass{0.04, 1.0}};
  c.tubes = {{0.4, 0.135, 0.06}, {x2, 0.135, 0.06}, {0.4, 0.405, 0.06}, {x2, 0.405, 0.06}};
  return c;
}

TEST(DefaultVoidageAreasTest, BesideRectanglesOfCloseTubesMeetAtTheMidpoint) {
  std::vector<std::string> notes;
  const std::vector<NamedArea> areas = DefaultVoidageAreas(TwoCloseLowerTubes(0.6), &notes);
  const NamedArea* beside = Find(areas, "beside lower tubes");
  ASSERT_NE(beside, nullptr);
  ASSERT_EQ(beside->rects.size(), 4u);
  ExpectRect(beside->rects[0], 0.26, 0.34, 0.075, 0.195);
  ExpectRect(beside->rects[1], 0.46, 0.5, 0.075, 0.195);
  ExpectRect(beside->rects[2], 0.5, 0.54, 0.075, 0.195);
  ExpectRect(beside->rects[3], 0.66, 0.74, 0.075, 0.195);
  EXPECT_NEAR(AreaOf(*beside), (0.08 + 0.08 + 0.08) * 0.12, kTol) << "the gap counted once";
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "voidage area \"beside lower tubes\": the rectangle right of the tube at x = 0.4 m, z = 0.135 m is cut "
            "at x = 0.5 m, midway to the tube at x = 0.6 m, z = 0.135 m: x 0.46 to 0.5 m instead of 0.46 to 0.54 m");
  EXPECT_EQ(notes[1],
            "voidage area \"beside lower tubes\": the rectangle left of the tube at x = 0.6 m, z = 0.135 m is cut "
            "at x = 0.5 m, midway to the tube at x = 0.4 m, z = 0.135 m: x 0.5 to 0.54 m instead of 0.46 to 0.54 m");
}

TEST(DefaultVoidageAreasTest, BesideRectanglesStayOutOfACloserNeighbour) {
  // Gap 0.03 m, under 2 d: uncut, the rectangle right of the first tube
  // (to x = 0.54 m) would reach 0.05 m into the second (from x = 0.49 m).
  // The midpoint x = 0.475 m lies in the gap, so neither reaches a tube.
  std::vector<std::string> notes;
  const StudyConfig c = TwoCloseLowerTubes(0.55);
  const std::vector<NamedArea> areas = DefaultVoidageAreas(c, &notes);
  const NamedArea* beside = Find(areas, "beside lower tubes");
  ASSERT_NE(beside, nullptr);
  ASSERT_EQ(beside->rects.size(), 4u);
  ExpectRect(beside->rects[1], 0.46, 0.475, 0.075, 0.195);
  ExpectRect(beside->rects[2], 0.475, 0.49, 0.075, 0.195);
  for (const Rect& r : beside->rects) {
    for (const TubeSpec& t : c.tubes) EXPECT_EQ(DiscRectArea(t.x, t.z, t.radius, r), 0.0) << t.x << " " << t.z;
  }
  EXPECT_EQ(notes.size(), 2u);
  // Touching tubes leave no room between them: no rectangle there, said.
  notes.clear();
  const std::vector<NamedArea> touching_areas = DefaultVoidageAreas(TwoCloseLowerTubes(0.52), &notes);
  const NamedArea* touching = Find(touching_areas, "beside lower tubes");
  ASSERT_NE(touching, nullptr);
  EXPECT_EQ(touching->rects.size(), 2u);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "voidage area \"beside lower tubes\": none right of the tube at x = 0.4 m, z = 0.135 m: no room between "
            "it and the tube at x = 0.52 m, z = 0.135 m");
}

// A staggered second row close above the first: the tube at x = 0.45 m,
// z = 0.24 m (bottom 0.18 m) dips into the rectangle right of the lower
// tube at x = 0.3 m (x 0.36-0.44 m, z 0.075-0.195 m). The rectangle stays
// (it is the area beside the lower tube), the note gives the tube's part
// inside it (0.00026077 m^2, a midpoint sum of the chord: 2.6077005e-4) and
// the area measured.
TEST(DefaultAreaNotesTest, ATubeReachingIntoARectangleIsSaidWithItsArea) {
  StudyConfig c;
  c.width = 1.0;
  c.height = 0.81;
  c.sizes = {SizeClass{0.04, 1.0}};
  c.tubes = {{0.3, 0.135, 0.06}, {0.7, 0.135, 0.06}, {0.45, 0.24, 0.06}};
  std::vector<std::string> notes;
  const std::vector<NamedArea> areas = DefaultVoidageAreas(c, &notes);
  const NamedArea* beside = Find(areas, "beside lower tubes");
  ASSERT_NE(beside, nullptr);
  ExpectRect(beside->rects[1], 0.36, 0.44, 0.075, 0.195);
  EXPECT_NEAR(DiscRectArea(0.45, 0.24, 0.06, beside->rects[1]), 2.6077005e-4, 1e-11);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0],
            "voidage area \"beside lower tubes\": the rectangle right of the tube at x = 0.3 m, z = 0.135 m holds "
            "0.00026077 m^2 of the tube at x = 0.45 m, z = 0.24 m, left out of the area measured (0.00933923 of "
            "0.0096 m^2)");
}

// A lower tube close to the floor: at z = 0.08 m (radius 0.06 m) its bottom
// is at 0.02 m, and the rectangle 1.5 d = 0.06 m below it would reach z =
// -0.04 m, below the bed, which rests on the baffle at baffle_z0 (0: the
// outlet). It is cut there; with the baffle starting lower (an outlet
// extension) the bed reaches lower, and so does the rectangle.
StudyConfig TubeNearTheFloor(double z, double baffle_z0) {
  StudyConfig c;
  c.width = 0.6;
  c.height = 0.81;
  c.sizes = {SizeClass{0.04, 1.0}};
  c.baffle_z0 = baffle_z0;
  c.tubes = {{0.3, z, 0.06}, {0.3, 0.405, 0.06}};
  return c;
}

TEST(DefaultVoidageAreasTest, TheAreaBelowATubeNearTheFloorIsCutAtTheBedsBottom) {
  std::vector<std::string> notes;
  const std::vector<NamedArea> areas = DefaultVoidageAreas(TubeNearTheFloor(0.08, 0.0), &notes);
  const NamedArea* below = Find(areas, "below lower tubes");
  ASSERT_NE(below, nullptr);
  ASSERT_EQ(below->rects.size(), 1u);
  ExpectRect(below->rects[0], 0.24, 0.36, 0.0, 0.02);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0],
            "voidage area \"below lower tubes\": the rectangle below the tube at x = 0.3 m, z = 0.08 m is cut at the "
            "bed's bottom (the baffle at z = 0 m): z 0 to 0.02 m instead of -0.04 to 0.02 m");
  // The baffle 0.03 m below the outlet: the bed, and the rectangle, start there.
  notes.clear();
  const std::vector<NamedArea> lower = DefaultVoidageAreas(TubeNearTheFloor(0.08, -0.03), &notes);
  ExpectRect(Find(lower, "below lower tubes")->rects[0], 0.24, 0.36, -0.03, 0.02);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("cut at the bed's bottom (the baffle at z = -0.03 m): z -0.03 to 0.02 m"),
            std::string::npos)
      << notes[0];
  // 0.1 m below: room for the whole rectangle, nothing to say.
  notes.clear();
  const std::vector<NamedArea> whole = DefaultVoidageAreas(TubeNearTheFloor(0.08, -0.1), &notes);
  ExpectRect(Find(whole, "below lower tubes")->rects[0], 0.24, 0.36, -0.04, 0.02);
  EXPECT_TRUE(notes.empty()) << notes.front();
}

TEST(DefaultVoidageAreasTest, ATubeOnTheFloorHasNoAreaBelowIt) {
  std::vector<std::string> notes;
  const std::vector<NamedArea> areas = DefaultVoidageAreas(TubeNearTheFloor(0.06, 0.0), &notes);
  EXPECT_EQ(Find(areas, "below lower tubes"), nullptr);
  ASSERT_NE(Find(areas, "beside lower tubes"), nullptr) << "beside it there is room";
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "voidage area \"below lower tubes\": none below the tube at x = 0.3 m, z = 0.06 m: no room between it "
            "and the bed's bottom (the baffle at z = 0 m)");
  EXPECT_EQ(notes[1], "voidage area \"below lower tubes\" not made: none of its rectangles has room");
}

TEST(DefaultRegionsTest, AFarNearAWallIsCutAtTheWall) {
  // FAR 0.10 m about x = 0.08 m would start at x = -0.02 m: it starts at the
  // wall, and MFRL (from the BL's edge, 0.08 m, to the FAR's, -0.02 m) has
  // no room and is not made.
  const std::vector<NamedArea> regions = DefaultRegions(TubeNearTheLeftWall(0.08), 0.08, 0.10);
  const NamedArea* far = Find(regions, "FAR");
  ASSERT_NE(far, nullptr);
  ASSERT_EQ(far->rects.size(), 1u);
  ExpectRect(far->rects[0], 0.0, 0.18, 0.0, 0.81);
  EXPECT_EQ(Find(regions, "MFRL"), nullptr);
  ASSERT_NE(Find(regions, "MFRR"), nullptr);
  ExpectRect(Find(regions, "MFRR")->rects[0], 0.18, 0.52, 0.0, 0.81);
}

// ---------------------------------------------------------------------------
// Notes: what the defaults leave out, and why, for the run to say.

// The notes other than those of a tube's part inside a region's rectangle
// (for the tests of the other notes).
std::vector<std::string> NotOfTubes(const std::vector<std::string>& notes) {
  std::vector<std::string> out;
  for (const std::string& n : notes) {
    if (n.find(" m^2 of ") == std::string::npos) out.push_back(n);
  }
  return out;
}

// The paper geometry cuts nothing; each FAR holds its column's three tubes,
// 3 pi (0.06 m)^2 = 0.0339292 m^2 of its 0.2 x 0.81 m, which the area
// measured leaves out (DefaultRegionsTest below gives the areas).
TEST(DefaultAreaNotesTest, ThePaperGeometryCutsNothingAndSaysTheFarsTubes) {
  std::vector<std::string> notes;
  DefaultRegions(PaperGeometry(), 0.08, 0.10, &notes);
  DefaultVoidageAreas(PaperGeometry(), &notes);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "region FAR about the tube column at x = 1.005 m: the rectangle x 0.905 to 1.105 m holds 0.0339292 m^2 "
            "of 3 tubes, left out of the area measured (0.128071 of 0.162 m^2)");
  EXPECT_EQ(notes[1],
            "region FAR about the tube column at x = 1.995 m: the rectangle x 1.895 to 2.095 m holds 0.0339292 m^2 "
            "of 3 tubes, left out of the area measured (0.128071 of 0.162 m^2)");
}

TEST(DefaultAreaNotesTest, ANarrowBedSaysWhichRegionsItHasNoRoomFor) {
  std::vector<std::string> notes;
  DefaultRegions(NarrowBed(), 0.08, 0.07, &notes);
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0],
            "region FAR about the tube column at x = 0.15 m: the rectangle x 0.08 to 0.22 m holds 0.00282743 m^2 "
            "of 1 tube, left out of the area measured (0.0251726 of 0.028 m^2)");
  notes = NotOfTubes(notes);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "region MFRL not made: no room between the left BL (to x = 0.08 m) and the FAR about the tube column "
            "at x = 0.15 m (from x = 0.08 m)");
  EXPECT_EQ(notes[1],
            "region MFRR not made: no room between the FAR about the tube column at x = 0.15 m (to x = 0.22 m) and "
            "the right BL (from x = 0.22 m)");
}

TEST(DefaultAreaNotesTest, TouchingFarsAndNoFarAreSaid) {
  StudyConfig c = PaperGeometry();
  c.tubes = {{1.425, 0.3, 0.06}, {1.575, 0.3, 0.06}};
  std::vector<std::string> overlapping;
  DefaultRegions(c, 0.08, 0.10, &overlapping);
  overlapping = NotOfTubes(overlapping);
  ASSERT_EQ(overlapping.size(), 1u);
  EXPECT_EQ(overlapping[0],
            "region MFRC not made: no room between the FAR about the tube column at x = 1.425 m (to x = 1.525 m) "
            "and the FAR about the tube column at x = 1.575 m (from x = 1.475 m)");
  std::vector<std::string> no_far;
  DefaultRegions(PaperGeometry(), 0.08, 0.0, &no_far);
  no_far = NotOfTubes(no_far);  // the MFRs then reach the tube columns' centres: half of each tube inside
  ASSERT_EQ(no_far.size(), 1u);
  EXPECT_EQ(no_far[0], "region FAR not made: the FAR half-width is 0");
}

TEST(DefaultAreaNotesTest, CutsAtAWallAreSaidWithTheBounds) {
  std::vector<std::string> notes;
  DefaultRegions(TubeNearTheLeftWall(0.08), 0.08, 0.10, &notes);
  notes = NotOfTubes(notes);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "region FAR about the tube column at x = 0.08 m cut at the left wall: x 0 to 0.18 m instead of -0.02 "
            "to 0.18 m");
  EXPECT_EQ(notes[1].rfind("region MFRL not made: no room between the left BL (to x = 0.08 m) and the FAR about "
                           "the tube column at x = 0.08 m (from x = 0 m)", 0), 0u) << notes[1];
  notes.clear();
  DefaultVoidageAreas(TubeNearTheLeftWall(0.10), &notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0],
            "voidage area \"beside lower tubes\": the rectangle left of the tube at x = 0.1 m, z = 0.135 m is cut "
            "at the left wall: x 0 to 0.04 m instead of -0.04 to 0.04 m");
  notes.clear();
  DefaultVoidageAreas(TubeNearTheLeftWall(0.06), &notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0],
            "voidage area \"beside lower tubes\": none left of the tube at x = 0.06 m, z = 0.135 m: no room "
            "between it and the left wall");
}

TEST(DefaultAreaNotesTest, ACaseWithoutTubesSaysWhyItHasNoTubeAreas) {
  StudyConfig c = PaperGeometry();
  c.tubes.clear();
  std::vector<std::string> notes;
  DefaultVoidageAreas(c, &notes);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0], "voidage area \"below lower tubes\" not made: the case has no tubes");
  EXPECT_EQ(notes[1], "voidage area \"beside lower tubes\" not made: the case has no tubes");
}

// ---------------------------------------------------------------------------
// CheckStudyConfig

// CheckStudyConfig is RunStudy's precondition guard, not a validator: the
// user's rules (K >= 1, fractions summing to 1, tubes inside the walls, the
// periodic depth) are the case library's (tests/case/case_validation_test.cc).

TEST(CheckStudyConfigTest, PaperGeometryMeetsThePreconditions) {
  const Status s = CheckStudyConfig(PaperGeometry());
  EXPECT_TRUE(s.ok()) << s.message();
}

TEST(CheckStudyConfigTest, UserRulesAreLeftToTheCaseLibrary) {
  StudyConfig c = PaperGeometry();
  c.time_scale = 0.5;                                        // K < 1
  c.sizes = {SizeClass{0.04, 0.5}, SizeClass{0.03, 0.3}};  // fractions sum to 0.8
  c.tubes.push_back({0.03, 0.5, 0.06});                      // crosses the left wall
  const Status s = CheckStudyConfig(c);
  EXPECT_TRUE(s.ok()) << s.message();
}

TEST(CheckStudyConfigTest, BrokenPreconditionsAreListedAtOnce) {
  StudyConfig c = PaperGeometry();
  c.tubes.clear();
  c.width = 0.03;        // narrower than a particle
  c.time_scale = 0.0;    // divides
  c.field_dx = 0.0;      // divides
  c.wall_material = 5;   // out of range
  const Status s = CheckStudyConfig(c);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  for (const char* part : {"precondition", "width 0.03", "largest diameter", "time_scale", "field_dx",
                           "material index 5"}) {
    EXPECT_NE(s.message().find(part), std::string::npos) << part << " in: " << s.message();
  }
}

TEST(CheckStudyConfigTest, AnAreaWithoutExtentIsRefusedByName) {
  StudyConfig c = PaperGeometry();
  c.regions = DefaultRegions(c, 0.08, 0.10);
  c.regions.push_back({"sliver", {{0.08, 0.07999999999999999, 0.0, 0.81}}});
  c.voidage_areas = {{"flat", {{0.3, 0.7, 0.2, 0.2}}}, {"none", {}}};
  const Status s = CheckStudyConfig(c);
  ASSERT_FALSE(s.ok());
  for (const char* part : {"regions[5] \"sliver\".rects[0] needs x0 < x1", "voidage_areas[0] \"flat\".rects[0]",
                           "voidage_areas[1] \"none\" has no rectangle"}) {
    EXPECT_NE(s.message().find(part), std::string::npos) << part << " in: " << s.message();
  }
}

TEST(CheckStudyConfigTest, RunStudyRefusesABrokenConfigBeforeAnyWork) {
  StudyConfig c = PaperGeometry();
  c.sizes.clear();
  Result<StudyResult> r = RunStudy(c, nullptr, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no size class"), std::string::npos) << r.status().message();
}

// ---------------------------------------------------------------------------
// Names

TEST(EngineVersionTest, NamesTheEngine) {
  EXPECT_EQ(std::string(EngineVersion()).rfind("hxdem-engine", 0), 0u) << EngineVersion();
}

}  // namespace
}  // namespace hxdem
