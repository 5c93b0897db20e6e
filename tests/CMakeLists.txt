# Unit, integration and browser tests, and the benchmarks.
