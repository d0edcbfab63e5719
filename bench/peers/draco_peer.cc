// The Draco adapter behind draco_peer.h (C++ because Draco is).
#include "draco_peer.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

struct bp_draco {
    uint32_t nv = 0;
    int speed = -1;
    draco::Mesh mesh;
    draco::PointAttribute *pos = nullptr;
    std::vector<uint32_t> map; // decoded point -> original vertex
    size_t conn_frame_bytes = 0;
};

static void set_positions(bp_draco *d, const float *xyz)
{
    for (uint32_t i = 0; i < d->nv; i++)
        d->pos->SetAttributeValue(draco::AttributeValueIndex(i), xyz + 3 * static_cast<size_t>(i));
}

static bool encode_one(bp_draco *d, const float *xyz, int qbits, draco::EncoderBuffer *buf)
{
    set_positions(d, xyz);
    draco::Encoder enc;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, qbits);
    if (d->speed >= 0)
        enc.SetSpeedOptions(d->speed, d->speed);
    enc.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
    return enc.EncodeMeshToBuffer(d->mesh, buf).ok();
}

static std::unique_ptr<draco::Mesh> decode_one(const uint8_t *p, size_t n)
{
    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char *>(p), n);
    draco::Decoder dec;
    auto res = dec.DecodeMeshFromBuffer(&db);
    if (!res.ok())
        return nullptr;
    return std::move(res).value();
}

extern "C" int bp_draco_create(bp_draco **out, const uint32_t *tris, uint32_t ntris, uint32_t nv,
                               int speed, char *msg, size_t len)
{
    *out = nullptr;
    std::unique_ptr<bp_draco> d(new bp_draco);
    d->nv = nv;
    d->speed = speed;
    d->mesh.set_num_points(nv);
    d->mesh.SetNumFaces(ntris);
    for (uint32_t t = 0; t < ntris; t++) {
        draco::Mesh::Face f;
        for (int c = 0; c < 3; c++)
            f[c] = draco::PointIndex(tris[3 * static_cast<size_t>(t) + c]);
        d->mesh.SetFace(draco::FaceIndex(t), f);
    }
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
            sizeof(float) * 3, 0);
    int id = d->mesh.AddAttribute(ga, true, nv);
    d->pos = d->mesh.attribute(id);
    // probe: x = vertex id, on a grid fine enough that every id decodes exactly
    int qbits = 2;
    while (qbits < 30 && (1u << qbits) - 1 < 2 * static_cast<uint64_t>(nv))
        qbits++;
    std::vector<float> probe(3 * static_cast<size_t>(nv), 0.0f);
    for (uint32_t i = 0; i < nv; i++)
        probe[3 * static_cast<size_t>(i)] = static_cast<float>(i);
    draco::EncoderBuffer buf;
    if (!encode_one(d.get(), probe.data(), qbits, &buf)) {
        snprintf(msg, len, "Draco cannot encode the probe frame");
        return -1;
    }
    auto m = decode_one(reinterpret_cast<const uint8_t *>(buf.data()), buf.size());
    const draco::PointAttribute *a = m ? m->GetNamedAttribute(draco::GeometryAttribute::POSITION) : nullptr;
    if (!a) {
        snprintf(msg, len, "Draco cannot decode the probe frame");
        return -1;
    }
    d->map.resize(m->num_points());
    for (uint32_t i = 0; i < m->num_points(); i++) {
        float x[3];
        a->ConvertValue<float, 3>(a->mapped_index(draco::PointIndex(i)), x);
        long v = std::lround(x[0]);
        if (v < 0 || v >= static_cast<long>(nv) || std::fabs(x[0] - static_cast<float>(v)) > 0.25f) {
            snprintf(msg, len, "Draco probe: decoded point %u has x = %g, not a vertex id", i,
                     static_cast<double>(x[0]));
            return -1;
        }
        d->map[i] = static_cast<uint32_t>(v);
    }
    // connectivity share: a frame whose positions are all equal
    std::vector<float> zero(3 * static_cast<size_t>(nv), 0.0f);
    draco::EncoderBuffer zb;
    if (encode_one(d.get(), zero.data(), 11, &zb))
        d->conn_frame_bytes = zb.size();
    *out = d.release();
    return 0;
}

extern "C" void bp_draco_destroy(bp_draco *d)
{
    delete d;
}

static void put_u32(std::vector<uint8_t> &o, uint32_t v)
{
    for (int b = 0; b < 4; b++)
        o.push_back(static_cast<uint8_t>(v >> (8 * b)));
}

extern "C" int bp_draco_encode(bp_draco *d, const float *pos, uint32_t nf, int qbits,
                               uint8_t **out, size_t *size, size_t *conn_bytes, char *msg,
                               size_t len)
{
    std::vector<uint8_t> o;
    for (uint32_t f = 0; f < nf; f++) {
        draco::EncoderBuffer buf;
        if (!encode_one(d, pos + 3 * static_cast<size_t>(d->nv) * f, qbits, &buf)) {
            snprintf(msg, len, "Draco cannot encode frame %u", f);
            return -1;
        }
        put_u32(o, static_cast<uint32_t>(buf.size()));
        o.insert(o.end(), buf.data(), buf.data() + buf.size());
    }
    *out = static_cast<uint8_t *>(malloc(o.size() ? o.size() : 1));
    if (!*out) {
        snprintf(msg, len, "out of memory");
        return -1;
    }
    memcpy(*out, o.data(), o.size());
    *size = o.size();
    *conn_bytes = d->conn_frame_bytes * nf;
    return 0;
}

extern "C" int bp_draco_decode(bp_draco *d, const uint8_t *in, size_t size, uint32_t nf,
                               float *frames, char *msg, size_t len)
{
    size_t off = 0;
    const size_t nv3 = 3 * static_cast<size_t>(d->nv);
    for (size_t i = 0; i < nv3 * nf; i++)
        frames[i] = NAN;
    for (uint32_t f = 0; f < nf; f++) {
        if (size - off < 4) {
            snprintf(msg, len, "frame %u: truncated", f);
            return -1;
        }
        uint32_t n = static_cast<uint32_t>(in[off]) | static_cast<uint32_t>(in[off + 1]) << 8 |
                     static_cast<uint32_t>(in[off + 2]) << 16 | static_cast<uint32_t>(in[off + 3]) << 24;
        off += 4;
        if (size - off < n) {
            snprintf(msg, len, "frame %u: truncated", f);
            return -1;
        }
        auto m = decode_one(in + off, n);
        off += n;
        const draco::PointAttribute *a = m ? m->GetNamedAttribute(draco::GeometryAttribute::POSITION) : nullptr;
        if (!a || m->num_points() != d->map.size()) {
            snprintf(msg, len, "frame %u: Draco decode failed or point count differs", f);
            return -1;
        }
        float *x = frames + nv3 * f;
        for (uint32_t i = 0; i < m->num_points(); i++)
            a->ConvertValue<float, 3>(a->mapped_index(draco::PointIndex(i)), x + 3 * static_cast<size_t>(d->map[i]));
    }
    if (off != size) {
        snprintf(msg, len, "bytes after the last frame");
        return -1;
    }
    return 0;
}

extern "C" double bp_draco_bound(const float *xyz, uint32_t nv, int qbits)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < 3 * static_cast<size_t>(nv); i++) {
        lo[i % 3] = std::fmin(lo[i % 3], xyz[i]);
        hi[i % 3] = std::fmax(hi[i % 3], xyz[i]);
    }
    double ext = std::fmax(hi[0] - lo[0], std::fmax(hi[1] - lo[1], hi[2] - lo[2]));
    double mag = std::fmax(std::fmax(std::fabs(lo[0]), std::fabs(hi[0])),
                           std::fmax(std::fmax(std::fabs(lo[1]), std::fabs(hi[1])),
                                     std::fmax(std::fabs(lo[2]), std::fabs(hi[2]))));
    return 0.5 * std::sqrt(3.0) * ext / static_cast<double>((1u << qbits) - 1) + 1e-6 * mag;
}
