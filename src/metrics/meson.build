lib_sources += files(
  'metrics.c',
  'percentile.c',
  'sted.c',
)
