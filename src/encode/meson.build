# Encoder-only: building the multilevel hierarchy (docs/pyramid.md, "Hierarchy").
lib_sources += files(
  'decimate.c',
  'heap.c',
  'quadric.c',
  'wmesh.c',
)
