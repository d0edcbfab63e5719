/* Decimal <-> float32; see number.h. */
#include "io/number.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Exact powers of ten in double: 10^22 is the largest that a double holds exactly. */
static const double pow10_exact[23] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};

/* Significant digits kept for the slow path. An exact float midpoint has at most 112
 * significant decimal digits, so 120 digits plus a sticky nonzero digit for anything cut
 * off round exactly like the full number. */
#define MAX_SLOW_DIGITS 120

static int lower(int c)
{
    return c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c;
}

static int is_word(const char *s, size_t n, const char *w)
{
    size_t k = strlen(w);
    if (n != k)
        return 0;
    for (size_t i = 0; i < k; i++)
        if (lower((unsigned char)s[i]) != w[i])
            return 0;
    return 1;
}

/* The exactly-rounded double d rounds to float correctly unless it sits exactly halfway
 * between two floats (then the decimal may lie on either side of that midpoint), or outside
 * the normal float range (subnormals round at a coarser bit, huge values may overflow). */
static int double_to_float_safe(double d, float *out)
{
    double a = fabs(d);
    if (!(a >= (double)FLT_MIN && a <= (double)FLT_MAX))
        return 0;
    uint64_t bits;
    memcpy(&bits, &d, sizeof bits);
    /* float keeps 23 of the 52 fraction bits; the 29 dropped ones are 100...0 at a tie */
    if ((bits & ((UINT64_C(1) << 29) - 1)) == (UINT64_C(1) << 28))
        return 0;
    *out = (float)d;
    return 1;
}

int rpl_parse_float(const char *s, size_t n, float *out)
{
    size_t i = 0;
    int neg = 0;
    if (i < n && (s[i] == '+' || s[i] == '-'))
        neg = s[i++] == '-';
    if (i < n && (lower((unsigned char)s[i]) == 'n' || lower((unsigned char)s[i]) == 'i')) {
        if (is_word(s + i, n - i, "nan") || is_word(s + i, n - i, "inf") ||
            is_word(s + i, n - i, "infinity"))
            return RPL_NUM_NONFINITE;
        return RPL_NUM_SYNTAX;
    }

    /* Mantissa: significant digits (leading zeros skipped) into sig[], the first 19 also into
     * m; exp10 is the power of ten the digit string must be scaled by. */
    char sig[MAX_SLOW_DIGITS + 2];
    size_t nsig = 0, ndigits = 0;
    int sticky = 0;
    uint64_t m = 0;
    int64_t exp10 = 0;
    int seen_point = 0;
    for (; i < n; i++) {
        char c = s[i];
        if (c == '.') {
            if (seen_point)
                return RPL_NUM_SYNTAX;
            seen_point = 1;
            continue;
        }
        if (c < '0' || c > '9')
            break;
        ndigits++;
        if (c == '0' && nsig == 0) {
            if (seen_point)
                exp10--;
            continue;
        }
        if (nsig < MAX_SLOW_DIGITS) {
            if (nsig < 19)
                m = 10 * m + (uint64_t)(c - '0');
            sig[nsig++] = c;
            if (seen_point)
                exp10--;
        } else {
            sticky |= c != '0';
            if (!seen_point)
                exp10++;
        }
    }
    if (ndigits == 0)
        return RPL_NUM_SYNTAX;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        int eneg = 0;
        if (i < n && (s[i] == '+' || s[i] == '-'))
            eneg = s[i++] == '-';
        size_t start = i;
        int64_t e = 0;
        for (; i < n && s[i] >= '0' && s[i] <= '9'; i++)
            if (e < 100000) /* saturate: anything beyond is 0 or overflow anyway */
                e = 10 * e + (s[i] - '0');
        if (i == start)
            return RPL_NUM_SYNTAX;
        exp10 += eneg ? -e : e;
    }
    if (i != n)
        return RPL_NUM_SYNTAX;
    if (nsig == 0) {
        *out = neg ? -0.0f : 0.0f;
        return RPL_NUM_OK;
    }

#if FLT_EVAL_METHOD == 0
    /* Clinger's fast path: m and 10^|e| are exact doubles, so one IEEE multiplication or
     * division gives the correctly rounded double. */
    if (nsig <= 19 && m <= (UINT64_C(1) << 53) && exp10 >= -22 && exp10 <= 22) {
        double d = (double)m;
        d = exp10 < 0 ? d / pow10_exact[-exp10] : d * pow10_exact[exp10];
        float f;
        if (double_to_float_safe(d, &f)) {
            *out = neg ? -f : f;
            return RPL_NUM_OK;
        }
    }
#endif

    /* Slow path: "[-]D...De<exp>" has no decimal point, so strtof reads it the same way in
     * every locale; it rounds correctly (glibc, musl and the BSDs do). */
    char buf[MAX_SLOW_DIGITS + 40];
    size_t k = 0;
    if (neg)
        buf[k++] = '-';
    memcpy(buf + k, sig, nsig);
    k += nsig;
    if (sticky) {
        buf[k++] = '1';
        exp10--;
    }
    if (exp10 > 1000000)
        exp10 = 1000000;
    if (exp10 < -1000000)
        exp10 = -1000000;
    snprintf(buf + k, sizeof buf - k, "e%lld", (long long)exp10);
    errno = 0;
    float f = strtof(buf, NULL);
    if (isinf(f))
        return RPL_NUM_NONFINITE;
    *out = f;
    return RPL_NUM_OK;
}

/* "%.<digits><conv>" of f with the locale's decimal point replaced by '.'; the length. */
static int format_conv(char *out, size_t cap, float f, int digits, int fixed)
{
    char tmp[64];
    int n = fixed ? snprintf(tmp, sizeof tmp, "%.*f", digits, (double)f)
                  : snprintf(tmp, sizeof tmp, "%.*g", digits, (double)f);
    if (n < 0 || (size_t)n >= sizeof tmp)
        n = 0;
    /* %g prints only sign, digits, the locale's decimal point and an exponent: any other
     * byte run is that decimal point. */
    size_t k = 0;
    for (int i = 0; i < n && k + 1 < cap; i++) {
        char c = tmp[i];
        if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == 'e') {
            out[k++] = c;
        } else {
            out[k++] = '.';
            while (i + 1 < n && !((tmp[i + 1] >= '0' && tmp[i + 1] <= '9') ||
                                  tmp[i + 1] == 'e'))
                i++;
        }
    }
    out[k] = '\0';
    return (int)k;
}

static int reads_back(const char *s, int n, float f)
{
    float back;
    return rpl_parse_float(s, (size_t)n, &back) == RPL_NUM_OK && !memcmp(&back, &f, 4);
}

int rpl_format_float(char *out, size_t cap, float f)
{
    /* the shortest of 6 .. 9 significant digits that reads back as f: text written with 6
     * to 8 digits (most sources) comes back as it was */
    for (int digits = 6; digits < 9; digits++) {
        int n = format_conv(out, cap, f, digits, 0);
        if (reads_back(out, n, f))
            return n;
    }
    return format_conv(out, cap, f, 9, 0);
}

int rpl_format_fixed(char *out, size_t cap, float f, unsigned decimals)
{
    if (decimals >= 1 && decimals <= 9 && fabsf(f) < 1e9f) {
        int n = format_conv(out, cap, f, (int)decimals, 1);
        if (reads_back(out, n, f))
            return n;
    }
    return rpl_format_float(out, cap, f);
}
