/* Fuzz target: JSON edit scripts (src/edit/script.h) on a fixed 12 x 12 waving grid. A
 * script either parses, and its edit set is then applied to one frame (with basis
 * smoothing), or fails with a status whose message starts with the script's name (out of
 * memory aside). File names in scripts resolve against the current folder. */
#include "edit/engine.h"
#include "edit/script.h"
#include "encode/decimate.h"
#include "fuzz.h"
#include "synth.h"

static rpl_anim anim;
static rpl_hierarchy hier;
static rpl_edit_pyramids blocks;
static rpl_edit_engine editor;
static double *out;

static void setup_once(void)
{
    static int done;
    if (done)
        return;
    done = 1;
    FUZZ_CHECK(synth_grid(&anim, 12, 12, 4) == RPL_OK);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.min_vertices = 8;
    FUZZ_CHECK(rpl_decimate(&hier, anim.mesh.tris, anim.mesh.ntris, anim.mesh.nverts,
                            anim.frames, &dp, NULL, NULL) == RPL_OK);
    rpl_edit_block b = {0, &hier};
    FUZZ_CHECK(rpl_edit_pyramids_init(&blocks, &b, 1, 1, anim.frames, anim.mesh.nverts,
                                    anim.nframes, 4, NULL) == RPL_OK);
    FUZZ_CHECK(rpl_edit_engine_init(&editor, &anim.mesh, anim.frames, anim.nframes,
                               rpl_edit_pyramids_provider(&blocks)) == RPL_OK);
    out = malloc(sizeof(double) * 3 * anim.mesh.nverts);
    FUZZ_CHECK(out != NULL);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    setup_once();
    char *buf = (char *)fuzz_copy(data, size);
    rpl_edit_set s;
    rpl_edit_set_init(&s);
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_edit_script_parse(buf, size, "fuzz.json", &editor, &anim.mesh, &s, &d);
    if (st == RPL_OK) {
        rpl_diag_clear(&d);
        uint32_t used = 0;
        FUZZ_CHECK(rpl_edit_engine_frame(&editor, &s, 1, 1, out, &used, &d) == RPL_OK);
        FUZZ_CHECK(used >= 1 && used <= 3);
    } else if (st != RPL_ERR_NOMEM) {
        fuzz_check_diag(&d, st, "fuzz.json");
    }
    rpl_edit_set_free(&s);
    free(buf);
    return 0;
}
