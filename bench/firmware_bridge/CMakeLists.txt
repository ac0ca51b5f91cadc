# firmware_bridge benchmarks: codec cost per frame and the bridge's CPU use at protocol rates.
swath_bench(bench_firmware_bridge SOURCES codec_bench.cpp bridge_cpu_bench.cpp
            LINKS swath_firmware_bridge)
