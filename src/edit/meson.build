# Editing (docs/editing.md): edit sets, the editor (filters, constraints, basis smoothing),
# pyramid providers. Uses analysis (encode/), so it is part of the encoder-side library.
lib_sources += files(
  'edit_set.c',
  'editor.c',
  'keys.c',
  'provider.c',
)
