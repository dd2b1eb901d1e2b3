# Engine verification tests: physics against analytic values, determinism,
# checkpoints and the engine's dependency rule. One executable per concept,
# each linked only to the engine (no RPC, database or file-format code).
set(HXDEM_ENGINE_TESTS
  material_test
  contact_normal_test
  contact_oblique_test
  rolling_friction_test
  slide_to_roll_test
  static_overlap_test
  wall_contacts_test
  history_test
  determinism_test
  dt_test
  thread_options_test
  engine_purity_test
  progress_estimate_test
  huge_pages_test
  neighbor_list_test
)

foreach(name IN LISTS HXDEM_ENGINE_TESTS)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE hxdem_engine GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${HXDEM_WARNINGS})
  # Passive OpenMP waiting: on a shared, oversubscribed machine spinning
  # threads starve each other (the 2-thread determinism run took 63 s instead
  # of 3 s at load 13 on 2 cores). It changes no result, only the waiting.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS engine)
endforeach()

# The purity test scans the engine's sources; point it at this checkout.
get_filename_component(HXDEM_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
target_compile_definitions(engine_purity_test PRIVATE HXDEM_SOURCE_DIR="${HXDEM_REPO_ROOT}")

# The study: its analyses and geometry (analysis.cc, study_geometry.cc)
# against hand-built configurations with known answers (milliseconds each),
# and its phases end to end (study.cc).
foreach(name analysis_test discharge_recorder_test study_geometry_test study_phases_test
             study_checkpoint_test poured_fill_test)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE hxdem_engine GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${HXDEM_WARNINGS})
endforeach()
foreach(name analysis_test discharge_recorder_test study_geometry_test)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS engine)
endforeach()

# RunStudy end to end. The StudyPhasesTest suite checks one reduced study
# (about 8 s) run once in SetUpTestSuite; ctest runs every discovered test in
# its own process, which would repeat that run per test (14 x). So the suite
# is one ctest test and only the other suites are discovered one by one.
gtest_discover_tests(study_phases_test TEST_FILTER "-StudyPhasesTest.*" DISCOVERY_TIMEOUT 30
                     PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS engine)
add_test(NAME StudyPhasesTest.SharedRun COMMAND study_phases_test --gtest_filter=StudyPhasesTest.*)
set_tests_properties(StudyPhasesTest.SharedRun PROPERTIES
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS engine TIMEOUT 300)

# Checkpointed studies: one reference run with checkpoints (about 2 s) shared
# by the suite, so the suite is one ctest test (as StudyPhasesTest).
add_test(NAME StudyCheckpointTest.SharedRun COMMAND study_checkpoint_test)
set_tests_properties(StudyCheckpointTest.SharedRun PROPERTIES
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS engine TIMEOUT 300)

# The poured fill: one poured and settled bed (a few seconds) shared by the
# suite, so the suite is one ctest test; its error and formula tests are
# discovered one by one.
gtest_discover_tests(poured_fill_test TEST_FILTER "-PouredFillTest.*" DISCOVERY_TIMEOUT 30
                     PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS engine)
add_test(NAME PouredFillTest.SharedRun COMMAND poured_fill_test --gtest_filter=PouredFillTest.*)
set_tests_properties(PouredFillTest.SharedRun PROPERTIES
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS engine TIMEOUT 300)
