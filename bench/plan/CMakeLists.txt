swath_bench(plan_bench SOURCES plan_bench.cpp LINKS swath_coverage)
