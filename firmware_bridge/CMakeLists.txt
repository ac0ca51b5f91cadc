# firmware_bridge/: the CAN protocol, transports, the base firmware (firmware/, C99) and its
# emulator.
add_subdirectory(firmware)
swath_library(swath_firmware_bridge LAYER firmware_bridge
  SOURCES transport.cpp socket_io.cpp protocol.cpp seqpacket_transport.cpp
          socketcan_transport.cpp fault_injection.cpp candump_log.cpp base_client.cpp
          base_emulator.cpp
  LINKS swath_base_firmware)

swath_test(firmware_bridge_protocol_test SOURCES protocol_test.cpp dbc_test.cpp golden_frames_test.cpp
           LINKS swath_firmware_bridge LABELS unit TIMEOUT 30)
swath_test(firmware_bridge_transport_test
           SOURCES seqpacket_transport_test.cpp socketcan_transport_test.cpp candump_log_test.cpp
           LINKS swath_firmware_bridge LABELS unit TIMEOUT 60)
swath_test(firmware_bridge_bridge_test SOURCES base_emulator_test.cpp base_client_test.cpp
           base_events_test.cpp two_process_test.cpp
           LINKS swath_firmware_bridge LABELS unit TIMEOUT 60)

swath_fuzz(firmware_bridge_decode_fuzz SOURCES decode_fuzz.cpp LINKS swath_firmware_bridge)
