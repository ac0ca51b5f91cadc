swath_bench(plan_bench SOURCES plan_bench.cpp LINKS swath_coverage)
if(TARGET swath_prepare)
  swath_executable(plan_breakdown LAYER tools SOURCES plan_breakdown.cpp
    LINKS swath_coverage swath_metrics swath_prepare swath_site swath_render)
endif()
