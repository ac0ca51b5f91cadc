swath_library(swath_checkpoint LAYER executor SOURCES checkpoint.cpp)
swath_test(checkpoint_test SOURCES checkpoint_test.cpp LINKS swath_checkpoint LABELS unit TIMEOUT 30)
