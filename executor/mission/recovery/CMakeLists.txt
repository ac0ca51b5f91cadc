# Spin, BackUp and undocking with their own motion checked on the combined costmap.
swath_library(swath_recovery LAYER executor SOURCES recovery_motions.cpp
              LINKS PUBLIC swath_costmap swath_docking)
swath_test(recovery_motions_test SOURCES recovery_motions_test.cpp LINKS swath_recovery
           LABELS unit TIMEOUT 30)
swath_test(retry_budget_test SOURCES retry_budget_test.cpp LABELS unit TIMEOUT 30)
