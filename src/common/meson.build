lib_sources += files(
  'mesh.c',
  'status.c',
  'topology.c',
)
