# The route-flashing protocol of `swath flash` and `swath-exec receive` (office and robot link it).
swath_library(swath_flash_protocol LAYER formats SOURCES flash_protocol.cpp flash_link.cpp
              LINKS swath_geo sodium)
swath_test(flash_protocol_test SOURCES flash_protocol_test.cpp
           LINKS swath_flash_protocol LABELS unit TIMEOUT 30)
swath_fuzz(flash_protocol_fuzz SOURCES flash_protocol_fuzz.cpp LINKS swath_flash_protocol)
