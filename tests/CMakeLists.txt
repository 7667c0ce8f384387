# One test program per module (several source files each), plus CLI and bad-input tests.
# Test data live under tests/ (reference/ has scipy-generated data and their generator).

function(pw_test_exe name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE libpolywear ${MATH_LIBRARY})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${PROJECT_SOURCE_DIR}/lib/core)
  target_compile_definitions(${name} PRIVATE
    PW_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    PW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
endfunction()

function(pw_test name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.c)
  # Any other test_*.c of the folder is a program of its own (its own main), e.g.
  # dynamics/test_track.c.
  foreach(src ${srcs})
    get_filename_component(stem ${src} NAME_WE)
    if(stem MATCHES "^test_" AND NOT stem STREQUAL name)
      list(REMOVE_ITEM srcs ${src})
      pw_test_exe(${stem} ${src})
    endif()
  endforeach()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE libpolywear ${MATH_LIBRARY})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${PROJECT_SOURCE_DIR}/lib/core)
  target_compile_definitions(${name} PRIVATE
    PW_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    PW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
endfunction()

pw_test(test_core core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/io)
  file(GLOB io_tests ${CMAKE_CURRENT_SOURCE_DIR}/io/*.c)
  if(io_tests)
    pw_test(test_io io)
  endif()
endif()
file(GLOB signal_tests ${CMAKE_CURRENT_SOURCE_DIR}/signal/*.c)
if(signal_tests)
  pw_test(test_signal signal)
endif()
foreach(mod contact model dynamics dynamics_fast calib sweep)
  file(GLOB mod_tests ${CMAKE_CURRENT_SOURCE_DIR}/${mod}/*.c)
  if(mod_tests)
    pw_test(test_${mod} ${mod})
  endif()
endforeach()
file(GLOB plot_tests ${CMAKE_CURRENT_SOURCE_DIR}/plot/*.c)
if(plot_tests AND POLYWEAR_WITH_PLOTS)
  pw_test(test_plot plot)
endif()

# Shell-driven tests of the command line (tests/cli/*.sh), each given the polywear binary.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
foreach(script ${cli_tests})
  get_filename_component(stem ${script} NAME_WE)
  add_test(NAME cli_${stem} COMMAND sh ${script} $<TARGET_FILE:polywear>
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli-work/${stem})
endforeach()

# libFuzzer targets for the parsers (clang only): cmake -DCMAKE_C_COMPILER=clang -DPOLYWEAR_FUZZ=ON
if(POLYWEAR_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# Install + consume test (pkg-config and find_package). Not in sanitizer builds: the consumer
# is compiled without the sanitizer runtime.
if(NOT POLYWEAR_SANITIZE)
  add_test(NAME install_consumer COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh
           $<TARGET_FILE:polywear> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install-work)
endif()

# The committed sample campaign (data-samples/campaign/) must be exactly what
# `polywear synth data-samples/synth/metro-3runs.yaml` makes (CSVs and campaign.yaml byte for
# byte, the sidecar without its invocation lines: data-samples/synth/check_campaign.sh).
# synth simulates 3 x 89 s (~60 s in a Release build): not under the sanitizers (~10x slower).
if(NOT POLYWEAR_SANITIZE)
  add_test(NAME sample_campaign_reproducible
           COMMAND sh ${PROJECT_SOURCE_DIR}/data-samples/synth/check_campaign.sh
                   $<TARGET_FILE:polywear> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/regen-campaign)
  set_tests_properties(sample_campaign_reproducible PROPERTIES TIMEOUT 400 LABELS slow)
endif()

# docs/cli.md is generated from the --help texts; it must be regenerated when they change
# (scripts/gen-cli-doc).
add_test(NAME docs_cli_current
         COMMAND sh -c "sh '${PROJECT_SOURCE_DIR}/scripts/gen-cli-doc' '$<TARGET_FILE:polywear>' '${CMAKE_CURRENT_BINARY_DIR}/cli.md' 2>/dev/null && diff -u '${PROJECT_SOURCE_DIR}/docs/cli.md' '${CMAKE_CURRENT_BINARY_DIR}/cli.md'")

# docs/examples/analyze_campaign.c: the tables of `polywear analyze` through the public API
# only (polywear/ headers, libpolywear), compared with the command's byte for byte.
add_executable(analyze_campaign ${PROJECT_SOURCE_DIR}/docs/examples/analyze_campaign.c)
target_link_libraries(analyze_campaign PRIVATE libpolywear ${MATH_LIBRARY})
add_test(NAME example_analyze_campaign
         COMMAND sh ${PROJECT_SOURCE_DIR}/docs/examples/check_analyze_campaign.sh
                 $<TARGET_FILE:polywear> $<TARGET_FILE:analyze_campaign>
                 ${PROJECT_SOURCE_DIR}/data-samples/campaign/campaign.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/example-analyze)
