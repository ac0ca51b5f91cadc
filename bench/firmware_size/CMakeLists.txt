# bench/firmware_size: flash and RAM of the base firmware cross-compiled for a Cortex-M4F.
# `cmake --build build/X --target bench_firmware_size` prints the table that
# firmware_bridge/README.md quotes (reported here; the unit test firmware_bridge_fw_cortex_m4
# holds the same build to its 16 KiB / 4 KiB budget).
add_custom_target(bench_firmware_size
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/firmware_bridge/firmware/cortex_m4/cross_build.py
          ${CMAKE_CURRENT_BINARY_DIR}/cortex_m4 --markdown
  COMMENT "Base firmware size on a Cortex-M4F (arm-none-eabi-gcc -Os)"
  USES_TERMINAL VERBATIM)
