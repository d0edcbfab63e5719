/* bench_peers: ripple against the codecs a user would pick instead, in one process.
 *
 * Every codec ("peer", ripple included) is a bp_peer: a name, a list of settings, and
 * encode / decode / verify callbacks on one sequence (bp_seq). The driver (bench_peers.c)
 * times encode and decode separately (median of several runs, one thread), measures the
 * decoded frames with ripple's own metrics (the same code for every peer) and reports.
 *
 * Rules every peer follows:
 * - encode() returns the complete bitstream a decoder needs (connectivity included); its size
 *   is the rate. Side information a peer needs only to map decoded vertices back to the
 *   original numbering (meshopt's reordering, Draco's traversal order) lives in the peer's
 *   state, is not counted and is the same for every setting.
 * - decode() rebuilds every frame from the bitstream alone (plus that mapping), in the
 *   original vertex order.
 * - verify() checks the decoded frames against what the codec promises (a quantiser's error
 *   bound, ripple's closed-loop reconstruction bit for bit, the decoded connectivity), so a
 *   broken decode cannot be measured as a good rate-distortion point.
 * Peers are used from one thread. */
#ifndef BENCH_PEERS_H
#define BENCH_PEERS_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/io.h>

/** The sequence under test (borrowed from the caller's rpl_anim). */
typedef struct bp_seq {
    const char *name;
    const rpl_anim *anim;
    uint32_t nv, nf, ntris;
    const uint32_t *tris; /**< 3 * ntris */
    const float *pos;     /**< nf * nv * 3 */
    double lo[3], hi[3];  /**< bounding box of the whole sequence */
    int zstd_level;       /**< level of every zstd-based peer */
} bp_seq;

enum { BP_MAX_SETTINGS = 16 };

typedef struct bp_peer bp_peer;
struct bp_peer {
    const char *name;   /**< e.g. "quant_delta_zstd" */
    const char *param;  /**< name of the setting: "bits", "qbits", "rel_step" */
    int family;         /**< BP_FAMILY_* : which peers "best of" compares against */
    size_t nset;
    double set[BP_MAX_SETTINGS];
    void *state;        /**< owned by the peer; freed by release() */
    size_t heap_peak;   /**< set by decode() when it measures its decoder's peak heap
                             (bytes, heap.h); 0 = not measured */
    /** Encodes the whole sequence at setting v: *out malloc'd (caller frees), *conn_bytes the
     * connectivity share of it (0 if not known). 0 ok, else -1 with msg filled. */
    int (*encode)(bp_peer *p, const bp_seq *s, double v, uint8_t **out, size_t *size,
                  size_t *conn_bytes, char *msg, size_t len);
    /** Decodes a bitstream of encode(v) into frames (nf * nv * 3 floats, caller-owned). */
    int (*decode)(bp_peer *p, const bp_seq *s, double v, const uint8_t *in, size_t size,
                  float *frames, char *msg, size_t len);
    /** Checks decoded frames; 0 ok (msg: what was checked), -1 failed (msg: why). */
    int (*verify)(bp_peer *p, const bp_seq *s, double v, const float *frames, char *msg,
                  size_t len);
    /** Called once per sequence before the first encode (not timed); may be NULL. */
    int (*prepare)(bp_peer *p, const bp_seq *s, char *msg, size_t len);
    /** Frees the per-sequence state; may be NULL. */
    void (*release)(bp_peer *p);
};

enum {
    BP_FAMILY_RIPPLE = 0,
    BP_FAMILY_PEER = 1,  /**< counted in "best peer" (Draco, meshopt+zstd, quant+delta+zstd) */
    BP_FAMILY_OTHER = 2, /**< shown, not in "best peer" (meshopt without zstd) */
};

/* The peers (peer_*.c); each fills p and returns 0, or returns -1 when not built in. quick
 * selects fewer settings. */
int bp_peer_ripple(bp_peer *p, int quick);
int bp_peer_quant_delta_zstd(bp_peer *p, int quick);
/** meshopt vertex codec on quantised frames: delta 0 absolute / 1 frame deltas; zstd 0/1. */
int bp_peer_meshopt(bp_peer *p, int quick, int delta, int zstd);
int bp_peer_draco(bp_peer *p, int quick, int speed);

/** Error bound check shared by the quantising peers: every decoded coordinate within
 * bound of the original (Euclidean per vertex). 0 ok; -1 with msg naming frame and vertex. */
int bp_check_bound(const bp_seq *s, const float *frames, double bound, char *msg, size_t len);

#endif
