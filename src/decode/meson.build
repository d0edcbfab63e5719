# The streaming decoder (include/ripple/decoder.h): built with or without the encoder.
lib_sources += files('decoder.c', 'memory.c')
