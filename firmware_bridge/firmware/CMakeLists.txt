# firmware_bridge/firmware/: the base MCU's firmware in freestanding C99. Built here for the
# host (BaseEmulator runs it) and, by the cross-compile test, for a Cortex-M4F.
swath_library(swath_base_firmware LAYER firmware_bridge
  SOURCES swath_fw_proto.c swath_fw_base.c)
set_target_properties(swath_base_firmware PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF)

# Host tests of the C code: the protocol rules through its API (gtest), the golden frames
# through its codec (a C program) and through the DBC by canmatrix, and the Cortex-M4F
# cross-compile with its link, library, recursion and size checks.
swath_test(firmware_bridge_fw_test SOURCES base_fw_test.cpp LINKS swath_base_firmware
           LABELS unit TIMEOUT 60)
if(SWATH_BUILD_TESTS)
  add_executable(firmware_bridge_fw_golden golden_frames_test.c)
  target_link_libraries(firmware_bridge_fw_golden swath_base_firmware m)
  target_compile_options(firmware_bridge_fw_golden PRIVATE ${SWATH_WARNINGS})
  set_target_properties(firmware_bridge_fw_golden PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                        C_EXTENSIONS OFF)
  add_dependencies(unit_all firmware_bridge_fw_golden)
  add_test(NAME firmware_bridge_fw_golden
           COMMAND firmware_bridge_fw_golden ${CMAKE_CURRENT_SOURCE_DIR}/golden_frames.txt)
  # Debian's python3 (the one python3-canmatrix installs into), not a python3 first on PATH.
  add_test(NAME firmware_bridge_fw_golden_dbc
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/golden_frames_dbc_test.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/golden_frames.txt
                   ${CMAKE_CURRENT_SOURCE_DIR}/../swath_base.dbc)
  add_test(NAME firmware_bridge_fw_cortex_m4
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cortex_m4/cross_build.py
                   ${CMAKE_CURRENT_BINARY_DIR}/cortex_m4)
  set_tests_properties(firmware_bridge_fw_golden firmware_bridge_fw_golden_dbc
                       firmware_bridge_fw_cortex_m4 PROPERTIES LABELS unit TIMEOUT 120)
endif()

swath_fuzz(firmware_bridge_fw_decode_fuzz SOURCES fw_decode_fuzz.c LINKS swath_base_firmware)
