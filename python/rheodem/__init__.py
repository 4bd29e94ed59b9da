"""Analysis of rheodem runs: statistics of time series, fits, tables and figures."""
