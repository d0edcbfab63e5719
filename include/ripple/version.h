/* ripple: library version. The single source of the version number: meson reads these
 * defines with cc.get_define(). The bitstream format has its own version, independent of
 * this one. */
#ifndef RIPPLE_VERSION_H
#define RIPPLE_VERSION_H

#define RPL_VERSION_MAJOR 0
#define RPL_VERSION_MINOR 1
#define RPL_VERSION_PATCH 0

/** The version as one comparable integer: major * 10000 + minor * 100 + patch. */
#define RPL_VERSION_NUMBER (RPL_VERSION_MAJOR * 10000 + RPL_VERSION_MINOR * 100 + RPL_VERSION_PATCH)

#endif /* RIPPLE_VERSION_H */
