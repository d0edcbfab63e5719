lib_sources += files(
  'metrics.c',
  'normals.c',
  'percentile.c',
  'sted.c',
)
