/* Internal: decimal text to float32, correctly rounded and independent of the locale.
 *
 * OBJ coordinates must round-trip bit for bit through "%.9g", and the C library's strtof()
 * reads the decimal point of LC_NUMERIC. This parser reads the token itself; the common case
 * (at most 19 significant digits, a small exponent) is computed exactly in double and rounded
 * once to float, and the rare rest goes to strtof() on a rewritten token that has no decimal
 * point, so no locale can change the result. */
#ifndef RPL_IO_NUMBER_H
#define RPL_IO_NUMBER_H

#include <stddef.h>

enum {
    RPL_NUM_OK = 0,
    RPL_NUM_SYNTAX = 1,    /**< not a decimal number */
    RPL_NUM_NONFINITE = 2, /**< "nan", "inf", "infinity" (any case, signed) or out of range */
};

/** Parses exactly the n bytes s[0..n) (no terminator needed) as a decimal floating-point
 * number: [+-] digits [. digits] [(e|E) [+-] digits], at least one digit in the mantissa.
 * Stores the correctly rounded float in *out on RPL_NUM_OK. */
int rpl_parse_float(const char *s, size_t n, float *out);

/** Formats f so that rpl_parse_float() (and strtof() in the "C" locale) gives f back bit for
 * bit: the shortest of "%.6g" .. "%.9g" that does, with whatever decimal point the locale
 * printed replaced by '.'. Returns the length written into out (at least 32 bytes). f must
 * be finite. */
int rpl_format_float(char *out, size_t cap, float f);

/** Formats f with exactly `decimals` (1 .. 9) digits after the point ("%.*f" with '.'
 * whatever the locale), for values known to be such decimals; when that would not read back
 * as f (a value that is not one, or too large), the rpl_format_float() form instead. Returns
 * the length written into out (at least 48 bytes). f must be finite. */
int rpl_format_fixed(char *out, size_t cap, float f, unsigned decimals);

#endif
