# File formats (OBJ, OBJ sequences, PC2, MDD) and atomic output files.
lib_sources += files(
  'anim.c',
  'atomic.c',
  'cache.c',
  'file.c',
  'format.c',
  'mdd.c',
  'number.c',
  'output.c',
  'obj.c',
  'pc2.c',
  'reader.c',
  'seq.c',
  'writer.c',
)
