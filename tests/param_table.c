/* Prints the encoder's table of bounds (rpl_encoder_param_bounds()) as the first three cells of
 * docs/params.md's rows, one a line: "| `rdo_lambda` | [0, 1000000) | 0.15 |". The test
 * doc_defaults (check_doc_defaults.sh) checks that the document has each. */
#include <stdio.h>

#include <ripple/encoder.h>

int main(void)
{
    size_t n = 0;
    const rpl_param_bound *t = rpl_encoder_param_bounds(&n);
    for (size_t i = 0; i < n; i++) {
        char range[96];
        rpl_param_bound_format(&t[i], range, sizeof range);
        printf("| `%s` | %s | %.10g |\n", t[i].field, range, t[i].def);
    }
    return n ? 0 : 1;
}
