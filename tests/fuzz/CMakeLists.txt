# libFuzzer targets (clang only); see tests/fuzz/README.md
