# Encoder-only: building the multilevel hierarchy (docs/pyramid.md, "Hierarchy"), analysis.
lib_sources += files(
  'adapt.c',
  'adapt_valid.c',
  'analysis.c',
  'coefenc.c',
  'container_write.c',
  'encoder.c',
  'decimate.c',
  'heap.c',
  'payload_hier_write.c',
  'payload_mesh_write.c',
  'quadric.c',
  'rangeenc.c',
  'ratecontrol.c',
  'teleport.c',
  'wmesh.c',
)
