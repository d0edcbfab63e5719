# Decoder side as well as encoder side: conventions, topology, the hierarchy's read side,
# relaxation operator, local frames, subdivision and synthesis.
lib_sources += files(
  'container.c',
  'crc32c.c',
  'frames.c',
  'hierarchy.c',
  'mesh.c',
  'payload_hier.c',
  'payload_mesh.c',
  'pyramid.c',
  'quant.c',
  'rangedec.c',
  'relax.c',
  'status.c',
  'sweep.c',
  'topology.c',
)
