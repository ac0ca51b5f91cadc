swath_library(swath_bt LAYER executor SOURCES bt.cpp bt_text.cpp trees.cpp)
swath_test(bt_test SOURCES bt_test.cpp trees_test.cpp alloc_counter.cpp LINKS swath_bt LABELS unit TIMEOUT 30)
