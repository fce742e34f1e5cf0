find_package(GTest REQUIRED)
include(GoogleTest)

# crushprobe_test(<name> <label>): tests/<name>.cpp -> one GoogleTest executable, every test labelled.
# Labels: unit (fast, default), integration (default, seconds), lammps (against LAMMPS; cheap ones default),
# long (not in the default suite: run with ctest -L long).
function(crushprobe_test name label)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE crushprobe_app GTest::gtest GTest::gtest_main ${ARGN})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

crushprobe_test(test_hertz_mindlin unit)
crushprobe_test(test_lammps_mindlin unit)
crushprobe_test(test_collisions unit)
crushprobe_test(test_energy unit)
crushprobe_test(test_walls unit)
crushprobe_test(test_invariance integration)
crushprobe_test(test_servo integration)

# Comparisons with LAMMPS (Debian liblammps, 29 Sep 2021) run in-process: label lammps.
if(CRUSHPROBE_LAMMPS)
  find_package(LAMMPS QUIET)
  if(LAMMPS_FOUND)
    crushprobe_test(test_lammps_frozen lammps LAMMPS::lammps)
    # The uncrushable probe and envelope against LAMMPS (minutes): label long, numbers in verification/REPORT.md.
    crushprobe_test(test_lammps_envelope long LAMMPS::lammps)
  endif()
endif()
# Stored LAMMPS references (lammps_refs/): needs no liblammps.
crushprobe_test(test_lammps_two_sphere lammps)
crushprobe_test(test_lammps_mode lammps)
# crushprobe_verify: all verification cases -> verification/REPORT.md (verification/README.md).
add_executable(crushprobe_verify ${CMAKE_SOURCE_DIR}/verification/verify.cpp)
target_link_libraries(crushprobe_verify PRIVATE crushprobe_core)
if(CRUSHPROBE_LAMMPS AND LAMMPS_FOUND)
  target_link_libraries(crushprobe_verify PRIVATE LAMMPS::lammps)
  target_compile_definitions(crushprobe_verify PRIVATE CRUSHPROBE_WITH_LAMMPS=1)
endif()
# The crushprobe half of bench/lammps_compare.sh (a benchmark, not a test).
add_executable(crushprobe_lammps_compare ${CMAKE_SOURCE_DIR}/bench/lammps_compare.cpp)
target_link_libraries(crushprobe_lammps_compare PRIVATE crushprobe_core)
crushprobe_test(test_config unit)
# The program itself: hostile input (one table row per case) and the golden regression (tests/golden/, own main:
# test_golden --update rewrites the references).
add_executable(test_cli_hostile test_cli_hostile.cpp)
target_link_libraries(test_cli_hostile PRIVATE crushprobe_core GTest::gtest GTest::gtest_main)  # core: its checkpoint fixtures
add_executable(test_golden test_golden.cpp)
target_link_libraries(test_golden PRIVATE GTest::gtest)
foreach(t test_cli_hostile test_golden)
  target_compile_definitions(${t} PRIVATE CRUSHPROBE_EXE="$<TARGET_FILE:crushprobe>" CRUSHPROBE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(${t} crushprobe)
endforeach()
gtest_discover_tests(test_cli_hostile PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_golden PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)
crushprobe_test(test_checkpoint integration)
crushprobe_test(test_guards unit)
crushprobe_test(test_probes integration)
# True-triaxial probes and deviatoric-plane envelopes (issue 17): analytic checks and a 300-grain envelope.
crushprobe_test(test_envelope_deviatoric integration)
crushprobe_test(test_io unit)
crushprobe_test(test_frames integration)
crushprobe_test(test_columns unit)
crushprobe_test(test_crushing_unit unit)
crushprobe_test(test_crushing integration)
crushprobe_test(test_probe_methods integration)
# Campaign runner: `crushprobe campaign` (app/campaign_cmd.cpp), MPI when available; its tests.
crushprobe_test(test_campaign integration)
add_test(NAME campaign_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_mpi.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(campaign_mpi PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME campaign_mpi_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_mpi_errors.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(campaign_mpi_errors PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME campaign_chain COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_chain.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(campaign_chain PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
# Deviatoric-plane campaigns with the energy ledger (issue 17): the tables of a deviatoric envelope job.
add_test(NAME campaign_deviatoric COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_deviatoric.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(campaign_deviatoric PROPERTIES LABELS integration TIMEOUT 300)
crushprobe_test(test_paths integration)
# paper_figures/ scripts on synthetic outputs with crushprobe's column names (Debian /usr/bin/python3).
add_test(NAME paper_figures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.sh)
set_tests_properties(paper_figures PROPERTIES LABELS unit)
# Walled compression vs LAMMPS (lammps_refs/walled_compression): the stored-reference test and the tool that
# regenerate.sh uses to write the specimen and run the crushprobe side by hand.
crushprobe_test(test_lammps_walled lammps)
add_executable(crushprobe_walled_prepare ${CMAKE_SOURCE_DIR}/lammps_refs/walled_compression/prepare.cpp)
target_link_libraries(crushprobe_walled_prepare PRIVATE crushprobe_core)
# Calibration driver on closed-form trials (unit) and `crushprobe calibrate` end to end on a tiny specimen.
crushprobe_test(test_calibration unit)
add_test(NAME cli_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_outputs.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(cli_outputs PROPERTIES LABELS integration TIMEOUT 600)
add_test(NAME cli_deviatoric COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_deviatoric.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(cli_deviatoric PROPERTIES LABELS integration TIMEOUT 600)
add_test(NAME cli_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_resume.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(cli_resume PROPERTIES LABELS integration TIMEOUT 900)
# A job's LAMMPS dump rerun by Debian's lmp (skips without it): label lammps, as the other LAMMPS comparisons.
add_test(NAME lammps_rerun COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps_rerun.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(lammps_rerun PROPERTIES LABELS lammps SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME cli_resume_path COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_resume_path.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(cli_resume_path PROPERTIES LABELS integration TIMEOUT 900)
add_test(NAME cli_resume_checkpoint COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_resume_checkpoint.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(cli_resume_checkpoint PROPERTIES LABELS integration TIMEOUT 900)
add_test(NAME cli_faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_faults.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(cli_faults PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME cli_calibrate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_calibrate.sh $<TARGET_FILE:crushprobe>)
set_tests_properties(cli_calibrate PROPERTIES LABELS integration TIMEOUT 600)
crushprobe_test(test_triaxial integration)
# Exact stops on the default specimen and model (issue 10): a few minutes.
crushprobe_test(test_exact_stop integration)
# The shared packing of the LAMMPS-mode packing references (lammps_refs/poly_packing, run by regenerate.sh).
add_executable(crushprobe_poly_packing_prepare ${CMAKE_SOURCE_DIR}/lammps_refs/poly_packing/prepare.cpp)
target_link_libraries(crushprobe_poly_packing_prepare PRIVATE crushprobe_core)
add_executable(crushprobe_envelope_packing_prepare ${CMAKE_SOURCE_DIR}/lammps_refs/envelope_packing/prepare.cpp)
target_link_libraries(crushprobe_envelope_packing_prepare PRIVATE crushprobe_core)
