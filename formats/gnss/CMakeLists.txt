swath_library(swath_gnss LAYER formats SOURCES gnss_parser.cpp)
swath_test(gnss_parser_test SOURCES gnss_parser_test.cpp LINKS swath_gnss LABELS unit TIMEOUT 60)
swath_fuzz(gnss_parser_fuzz SOURCES gnss_parser_fuzz.cpp LINKS swath_gnss)
