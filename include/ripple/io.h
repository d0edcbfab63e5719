/* ripple: reading and writing animation files (encoder-side library only).
 *
 * Formats:
 * - OBJ: one file is the connectivity plus one frame; a sequence is a directory of .obj files
 *   or a printf pattern with one integer conversion ("frame_%04d.obj"), frames ordered by
 *   their number. Every file of a sequence must have the first file's faces. Polygons are
 *   fan-triangulated (rpl_mesh.nfanned counts them); "v", "vt", "f" with v, v/vt, v//vn and
 *   v/vt/vn corners, negative (relative) indices, comments and CRLF line ends are accepted;
 *   other statements (vn, o, g, s, usemtl, mtllib, l, p, ...) are ignored.
 * - PC2 (Point Cache 2): little-endian, 32-byte header "POINTCACHE2\0", version 1, points,
 *   start frame, sample rate, samples, then float32 xyz per point and sample.
 * - MDD: big-endian int32 frame count, int32 point count, float32 time per frame, then
 *   float32 xyz per point and frame; the variant with one extra rest frame before the frames
 *   is accepted (and the rest frame skipped).
 * PC2 and MDD hold positions only; their connectivity comes from an OBJ: the one named in
 * rpl_read_opts.mesh_path, else the .obj of the same base name beside the cache, else the only
 * .obj in the cache's directory.
 *
 * Errors: every function with a rpl_diag * fills it (when not NULL) with a message that names
 * the file and the line / byte / frame / vertex. Nothing is allocated from a count read from a
 * file before that count is checked against the limits and against the size of the file.
 *
 * Thread safety: readers and writers are independent objects; use each from one thread.
 */
#ifndef RIPPLE_IO_H
#define RIPPLE_IO_H

#include "common.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/** File formats. */
typedef enum rpl_format {
    RPL_FORMAT_AUTO = 0, /**< from the path: a directory, a %d pattern, or the extension */
    RPL_FORMAT_OBJ = 1,  /**< one .obj file, or a sequence of them */
    RPL_FORMAT_PC2 = 2,
    RPL_FORMAT_MDD = 3,
} rpl_format;

/** A static name of a format ("obj", "pc2", "mdd", "auto"); never NULL. */
RPL_API const char *rpl_format_name(rpl_format f);

/** The format a reader (for_write 0) or a writer with RPL_FORMAT_AUTO (for_write nonzero)
 * takes path for: a directory or a printf pattern with one integer conversion is an OBJ
 * sequence, else the extension decides (an existing file is never taken for a pattern).
 * @return RPL_OK with *out set; RPL_ERR_IO (reading a path that does not exist, with the
 *         system's reason), RPL_ERR_INVALID_ARG (an unknown extension, a malformed pattern,
 *         NULL), RPL_ERR_NOMEM; diag names path.
 * Looks at the file system (stat), changes nothing. Thread-safe. */
RPL_API int rpl_format_resolve(const char *path, int for_write, rpl_format *out,
                               rpl_diag *diag);

/** Options of rpl_reader_open(). Zero-initialise, then set what you need; a zero limit
 * means the default of rpl_limits_default(). */
typedef struct rpl_read_opts {
    rpl_format format;     /**< RPL_FORMAT_AUTO to guess from the path */
    const char *mesh_path; /**< the connectivity OBJ of a PC2 / MDD, or NULL to search */
    rpl_limits limits;
} rpl_read_opts;

/** What a reader knows about its animation after opening. */
typedef struct rpl_anim_info {
    rpl_format format;
    uint32_t nframes;       /**< frames the reader will deliver */
    double frame_rate;      /**< frames per second, 0 when the format does not say (PC2 has
                                 no rate; MDD: from its frame times) */
    double start_time;      /**< PC2: its start frame (in frames); MDD: the first frame's
                                 time; 0 if unknown */
    uint32_t nfiles;        /**< OBJ sequence: files; otherwise 1 */
    uint32_t mdd_rest_frame;/**< MDD: 1 when the file had an extra rest frame (skipped) */
    char mesh_path[1024];   /**< the OBJ the connectivity came from */
} rpl_anim_info;

typedef struct rpl_reader rpl_reader;

/** Opens an animation for reading frame by frame.
 * @param out   receives the reader (NULL on failure); release it with rpl_reader_close()
 * @param path  a file, a directory of OBJ frames or a printf pattern
 * @param opts  options, or NULL for defaults
 * @return RPL_OK or an error (RPL_ERR_IO, RPL_ERR_FORMAT, RPL_ERR_TRUNCATED, RPL_ERR_LIMIT,
 *         RPL_ERR_MISMATCH, RPL_ERR_NONFINITE, RPL_ERR_RANGE, RPL_ERR_EMPTY, RPL_ERR_NOMEM).
 * Reads the connectivity and validates every header; frames are read later. Allocates the
 * mesh and O(nverts) buffers; a PC2 / MDD file stays open until close. */
RPL_API int rpl_reader_open(rpl_reader **out, const char *path, const rpl_read_opts *opts,
                            rpl_diag *diag);

/** The connectivity; owned by the reader, valid until rpl_reader_close(). */
RPL_API const rpl_mesh *rpl_reader_mesh(const rpl_reader *r);

/** Fills info. Always succeeds on an open reader. */
RPL_API void rpl_reader_info(const rpl_reader *r, rpl_anim_info *info);

/** Reads the next frame into xyz (3*nverts floats, caller-owned).
 * @return RPL_OK when a frame was read, RPL_END after the last frame, or an error
 *         (truncation, NaN / Inf naming frame and vertex, a frame file whose faces differ).
 * Does not allocate except that an OBJ sequence reads each file into a reused buffer. */
RPL_API int rpl_reader_read_frame(rpl_reader *r, float *xyz, rpl_diag *diag);

/** Goes back to the first frame (for a second pass). */
RPL_API int rpl_reader_rewind(rpl_reader *r, rpl_diag *diag);

/** Closes the reader and sets *r to NULL; NULL and *r == NULL are ignored. */
RPL_API void rpl_reader_close(rpl_reader **r);

/** Calls fn(user, file) for every file r reads: a PC2 / MDD cache and its connectivity OBJ,
 * or each OBJ file of a sequence in frame order (so that a program can refuse an output
 * that would replace one of its inputs). Each name is valid during its call.
 * @return RPL_OK; fn's first negative return, where the calls stop; RPL_ERR_INVALID_ARG
 *         (NULL). Does not allocate or touch the files; use r from one thread. */
RPL_API int rpl_reader_files(const rpl_reader *r, int (*fn)(void *user, const char *file),
                             void *user);

/** A whole animation in memory (tests, small tools). Owns its arrays. */
typedef struct rpl_anim {
    rpl_mesh mesh;
    uint32_t nframes;
    float *frames;    /**< nframes * 3 * mesh.nverts */
    double frame_rate;
} rpl_anim;

/** Reads every frame of path into a (zeroed first). Free with rpl_anim_free(). */
RPL_API int rpl_anim_load(rpl_anim *a, const char *path, const rpl_read_opts *opts,
                          rpl_diag *diag);

/** rpl_anim_load() on an open reader: reads the frames r has not delivered yet into a
 * (zeroed first; every frame when r is fresh) and moves r's connectivity there, leaving r
 * an empty mesh; the caller still closes r. Errors as rpl_reader_read_frame(), RPL_ERR_NOMEM,
 * RPL_ERR_INVALID_ARG (NULL); a is empty on failure. Free a with rpl_anim_free(). */
RPL_API int rpl_anim_read(rpl_anim *a, rpl_reader *r, rpl_diag *diag);

/** Releases the arrays of a and zeroes it; NULL is ignored. */
RPL_API void rpl_anim_free(rpl_anim *a);

/** Options of rpl_writer_open(). Zero-initialise, then set what you need. */
typedef struct rpl_write_opts {
    rpl_format format; /**< RPL_FORMAT_AUTO: from the extension (.obj, .pc2, .mdd) */
    int force;         /**< nonzero: replace existing outputs */
    uint32_t nframes;  /**< frames that will be written (PC2 / MDD headers need it) */
    double frame_rate; /**< MDD: frames per time unit for the frame times (0: 1 per unit);
                            PC2 always records a sample rate of 1 frame per sample */
    double start_time; /**< MDD: time of the first frame; PC2: its start frame */
    const char *mesh_path; /**< PC2 / MDD: also write the connectivity there, as an OBJ
                                with the first frame's positions (what
                                rpl_obj_write_mesh() writes), committed and aborted together
                                with the cache; NULL: none. Ignored for OBJ outputs. */
} rpl_write_opts;

typedef struct rpl_writer rpl_writer;

/** Opens an animation for writing.
 * @param path OBJ: a file name when nframes == 1, else a printf pattern with one integer
 *             conversion (frames numbered from 0) or an existing directory (frames written
 *             as frame_%04d.obj in it); PC2 / MDD: the cache file (positions only: write the
 *             connectivity with rpl_obj_write_mesh()).
 * @param mesh connectivity; the writer keeps a pointer to it, so it must stay valid until
 *             rpl_writer_commit() or rpl_writer_abort(). An OBJ sequence writes each frame
 *             with the mesh as it is at that rpl_writer_write_frame() (its triangles may
 *             change between frames, its vertex count not: ripple decode --level on a
 *             hierarchy that changes); a PC2 / MDD's connectivity is the first frame's
 * Everything is written to temporary files in the target directory; only rpl_writer_commit()
 * renames them into place. An existing output (opts->mesh_path included) is an error
 * (RPL_ERR_EXISTS) unless opts->force. */
RPL_API int rpl_writer_open(rpl_writer **out, const char *path, const rpl_mesh *mesh,
                            const rpl_write_opts *opts, rpl_diag *diag);

/** Calls fn(user, file) for every file rpl_writer_open(path, ..., opts) would create and
 * rpl_writer_commit() move into place: the PC2 / MDD cache and opts->mesh_path, or each frame
 * file of an OBJ output (opts->nframes of them, named as the writer names them), so that a
 * program can check its outputs against its inputs before any work. Each name is valid
 * during its call.
 * @return RPL_OK; fn's first negative return, where the calls stop; the errors of
 *         rpl_writer_open() for a path it refuses (RPL_ERR_INVALID_ARG: an unknown format, OBJ
 *         frames without a pattern or directory; RPL_ERR_NOMEM), with diag filled.
 * Looks at the file system (stat), creates nothing. Thread-safe. */
RPL_API int rpl_writer_targets(const char *path, const rpl_write_opts *opts,
                               int (*fn)(void *user, const char *file), void *user,
                               rpl_diag *diag);

/** Writes the next frame (3*nverts floats). Rejects NaN / Inf (naming frame and vertex). */
RPL_API int rpl_writer_write_frame(rpl_writer *w, const float *xyz, rpl_diag *diag);

/** Checks that opts->nframes frames were written, flushes, and renames the temporary files
 * into place (the connectivity of opts->mesh_path first). Frees the writer and sets *w to
 * NULL whatever the outcome; on failure nothing of the output is left behind. */
RPL_API int rpl_writer_commit(rpl_writer **w, rpl_diag *diag);

/** Removes the temporary files, frees the writer, sets *w to NULL. NULL is ignored. */
RPL_API void rpl_writer_abort(rpl_writer **w);

/** Writes one OBJ file (atomically, as the writer does) holding mesh and the positions xyz:
 * the connectivity file of a PC2 / MDD cache. */
RPL_API int rpl_obj_write_mesh(const char *path, const rpl_mesh *mesh, const float *xyz,
                               int force, rpl_diag *diag);

/** Writes a whole animation with a writer (opts->nframes is taken from a). */
RPL_API int rpl_anim_save(const rpl_anim *a, const char *path, const rpl_write_opts *opts,
                          rpl_diag *diag);

/** Whether a file could be written at path, checked before any work (nothing is created):
 * RPL_OK; RPL_ERR_EXISTS (naming the file) when it exists and !force; RPL_ERR_IO when its
 * folder does not exist or path is a folder; RPL_ERR_INVALID_ARG (NULL). Thread-safe. */
RPL_API int rpl_output_check(const char *path, int force, rpl_diag *diag);

/** Writes size bytes of data to the file path atomically, as the writers do: a temporary
 * file in path's folder, flushed and fsync'd, then moved into place (an existing file is
 * replaced only when force; without force a file created meanwhile is not replaced either).
 * On failure nothing of the output is left. RPL_OK, RPL_ERR_EXISTS, RPL_ERR_IO (naming the
 * file: cannot create, write or rename), RPL_ERR_NOMEM, RPL_ERR_INVALID_ARG. Allocates only
 * the temporary name. Thread-safe for distinct paths. */
RPL_API int rpl_write_file(const char *path, const void *data, size_t size, int force,
                           rpl_diag *diag);

/** For programs: makes a fatal signal (SIGHUP, SIGINT, SIGQUIT, SIGTERM) remove the
 * temporary files of every output being written (rpl_writer_*, rpl_obj_write_mesh(),
 * rpl_write_file()), then end the process as the signal would have (its default action,
 * raised again). An output whose commit is under way is finished first (the library holds
 * these signals while it moves files into place), so a signal leaves every output whole or
 * absent. A signal the process ignores stays ignored; a handler the process installs later
 * replaces this one.
 * Call it once at start, before any thread is created: it changes process-wide signal
 * dispositions, so a library inside someone else's program must leave it to the program.
 * The handler only calls unlink() (async-signal-safe) on a lock-free list.
 * @return RPL_OK, or RPL_ERR_UNSUPPORTED where pointers are not lock-free atomics (nothing
 *         is installed then). */
RPL_API int rpl_output_cleanup_on_signals(void);

#ifdef __cplusplus
}
#endif

#endif /* RIPPLE_IO_H */
