# Localization hot paths: EKF predict/update cost per cycle and GNSS parser throughput.
swath_bench(bench_localization SOURCES localization_bench.cpp
            LINKS swath_localization swath_gnss swath_geo)
if(TARGET bench_localization)
  target_compile_definitions(bench_localization PRIVATE
                             SWATH_SOURCE_DIR_BENCH="${PROJECT_SOURCE_DIR}")
endif()
