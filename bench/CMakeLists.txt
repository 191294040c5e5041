# voxsmith-bench: speed and memory, outside the test suite's pass/fail.
