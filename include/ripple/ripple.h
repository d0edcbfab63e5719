/* ripple: deforming-mesh animation compression and editing.
 *
 * The umbrella header: includes every public header this build of the library provides.
 * Start with common.h (status codes, diagnostics, limits, conventions), then mesh.h
 * (connectivity and topology), io.h (animation files), metrics.h (rate and error),
 * encoder.h and decoder.h (the .rpl codec), edit.h (editing in the pyramid).
 */
#ifndef RIPPLE_RIPPLE_H
#define RIPPLE_RIPPLE_H

#include "version.h"
#include "common.h"
#include "mesh.h"
#include "io.h"
#include "metrics.h"
#include "decoder.h"
#include "encoder.h"
#include "edit.h"

#endif /* RIPPLE_RIPPLE_H */
