# Google Benchmark binaries (controllers issue).
