# Benchmarks: binaries that print tables (not tests).
