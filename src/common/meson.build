lib_sources += files(
  'frames.c',
  'mesh.c',
  'relax.c',
  'status.c',
  'topology.c',
)
lib_sources += files('hierarchy.c')
