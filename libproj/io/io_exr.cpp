/* io_exr.cpp — OpenEXR read and written directly with the OpenEXR C++
 * library: EXR is the pipe format, and going through OpenImageIO cost
 * every pipeline stage its start-up and a copy of every pixel.
 *
 * Reading works from bytes in memory (a mapped file, or standard input
 * read whole) through a memory-mapped Imf::IStream. The header is parsed
 * on its own first and checked (size, channels, claimed pixels for the
 * file's bytes) before OpenEXR allocates anything for the pixels; the
 * first part, top level of a scanline or tiled file is read as float
 * straight into the padded image (OpenEXR converts half and uint; uint is
 * normalised by 2^32 − 1, as OpenImageIO did). Channels come in the order
 * OpenImageIO gave them: by layer, then R G B Y A before the others, the
 * others in the file's (alphabetical) order. Samples of all types are
 * float in memory; img->type is float if any channel is float or uint,
 * else half. The colour space is "linear" unless an "oiio:ColorSpace"
 * string says otherwise.
 *
 * Writing streams to a file descriptor (seeking, for the line offset
 * table written last) or into memory for a pipe. Uncompressed, ZIP and
 * ZIPS scanline files are written here, by threads, line by line from
 * the image (ZIP's chunks deflated with libdeflate); the other
 * compressions and tiled mip-maps by OpenEXR, through a band of clamped
 * rows, so that no whole copy of the image is made. The
 * `envmap` attribute and its OpenImageIO spelling "textureformat" are
 * written for "envmap" metadata, "worldproj:*" as strings; nothing
 * time-dependent, so the same image gives the same bytes.
 *
 * Every OpenEXR exception becomes a status here.
 */
#include "io/io_private.h"

#include <ImfChannelList.h>
#include <ImfCompressionAttribute.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <ImfTiledOutputFile.h>
#include <ImfVersion.h>
#include <Iex.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <libdeflate.h>
#include <strings.h>
#include <unistd.h>

namespace {

/* Bytes in memory as an OpenEXR input stream (memory-mapped: OpenEXR then
 * reads chunks in place rather than copying them). */
class MemIStream : public Imf::IStream {
  public:
    MemIStream(const unsigned char *b, size_t n, const char *name)
        : Imf::IStream(name), b_(b), n_(n) {}
    bool isMemoryMapped() const override { return true; }
    bool read(char c[], int n) override
    {
        std::memcpy(c, take(n), (size_t)n);
        return pos_ < n_;
    }
    char *readMemoryMapped(int n) override
    {
        return const_cast<char *>(reinterpret_cast<const char *>(take(n)));
    }
    uint64_t tellg() override { return pos_; }
    void seekg(uint64_t pos) override { pos_ = pos; }

  private:
    const unsigned char *take(int n)
    {
        if (n < 0 || pos_ > n_ || (size_t)n > n_ - pos_)
            throw Iex::InputExc("unexpected end of file");
        const unsigned char *p = b_ + pos_;
        pos_ += (size_t)n;
        return p;
    }
    const unsigned char *b_;
    size_t n_;
    uint64_t pos_ = 0;
};

/* An output stream to a file descriptor (pwrite at the stream's position,
 * so that OpenEXR can seek back to its offset table) or, with fd < 0, into
 * memory. A failed write records errno and throws. */
class FdOStream : public Imf::OStream {
  public:
    explicit FdOStream(int fd) : Imf::OStream("output"), fd_(fd) {}
    ~FdOStream() override { std::free(buf_.data); }
    FdOStream(const FdOStream &) = delete;
    FdOStream &operator=(const FdOStream &) = delete;
    void write(const char c[], int n) override
    {
        if (fd_ < 0) {
            if (wp__bytes_reserve(&buf_, pos_ + (size_t)n) != 0)
                throw std::bad_alloc();
            std::memcpy(buf_.data + pos_, c, (size_t)n);
            buf_.size = std::max<size_t>(buf_.size, pos_ + (size_t)n);
        } else {
            size_t done = 0;
            while (done < (size_t)n) {
                ssize_t w = ::pwrite(fd_, c + done, (size_t)n - done, (off_t)(pos_ + done));
                if (w < 0 && errno == EINTR)
                    continue;
                if (w <= 0) {
                    errno_ = w < 0 ? errno : EIO;
                    throw Iex::IoExc("write failed");
                }
                done += (size_t)w;
            }
        }
        pos_ += (size_t)n;
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t pos) override { pos_ = pos; }
    const wp__bytes &bytes() const { return buf_; }
    int error() const { return errno_; }
    /* The stream's bytes end at n or later (in memory: its buffer holds n
     * bytes, zeros where not yet written); false when out of memory. */
    bool extend(size_t n)
    {
        if (fd_ >= 0)
            return true;
        if (wp__bytes_reserve(&buf_, n) != 0)
            return false;
        if (n > buf_.size) {
            std::memset(buf_.data + buf_.size, 0, n - buf_.size);
            buf_.size = n;
        }
        return true;
    }
    /* Writes n bytes at offset off (within what extend made room for),
     * callable from several threads at once; false (errno recorded) when
     * a write fails. */
    bool put_at(uint64_t off, const void *p, size_t n)
    {
        if (fd_ < 0) {
            std::memcpy(buf_.data + off, p, n);
            return true;
        }
        const char *c = static_cast<const char *>(p);
        for (size_t done = 0; done < n;) {
            ssize_t w = ::pwrite(fd_, c + done, n - done, (off_t)(off + done));
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0) {
                int e = w < 0 ? errno : EIO, none = 0;
                put_errno_.compare_exchange_strong(none, e);
                return false;
            }
            done += (size_t)w;
        }
        return true;
    }
    int put_error() const { return put_errno_.load(); }
    void record(int e) { errno_ = e; }
    /* Room for n bytes in memory at once, so that the buffer is not
     * copied as it grows (a guess: a failure here only means growing),
     * faulted in at once. */
    void reserve(size_t n)
    {
        if (fd_ < 0 && wp__bytes_reserve(&buf_, n) == 0)
            wp__populate(buf_.data, buf_.cap);
    }

  private:
    int fd_;
    uint64_t pos_ = 0;
    wp__bytes buf_ = {nullptr, 0, 0};
    int errno_ = 0;
    std::atomic<int> put_errno_{0};
};

/* OpenEXR's thread pool (the library's only global setting, as
 * OpenImageIO set it): one thread a core for compression. */
void init_threads()
{
    static std::once_flag once;
    std::call_once(once, [] {
        unsigned n = std::thread::hardware_concurrency();
        Imf::setGlobalThreadCount((int)std::min(n ? n : 1u, 64u));
    });
}

/* The most pixels a byte of a scanline file compressed this way can hold
 * (see io.cpp's notes on lying headers): no compression stores at least
 * two bytes a sample, run lengths 128 samples in 2 bytes, B44 a 4×4 block
 * in 3 bytes, the deflate-based ones stay under 1032:1, DWA keeps one DC
 * value per 8×8 block and deflates those. */
double max_pixels_per_byte(Imf::Compression c)
{
    switch (c) {
    case Imf::NO_COMPRESSION: return 1;
    case Imf::RLE_COMPRESSION: return 128;
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION: return 20;
    case Imf::ZIP_COMPRESSION:
    case Imf::ZIPS_COMPRESSION:
    case Imf::PIZ_COMPRESSION:
    case Imf::PXR24_COMPRESSION: return 2100;
    default: return 1e5;
    }
}

/* OpenImageIO's channel order: by layer ("" first), then R G B Y A (and
 * their long names) before the rest, the rest in file order. */
int channel_rank(const std::string &full)
{
    static const char *const special[] = {"R", "Red", "G", "Green", "B", "Blue", "Y",
                                          "real", "imag", "A", "Alpha", "AR", "RA",
                                          "AG", "GA", "AB", "BA", "Z", "Depth", "Zback"};
    size_t dot = full.rfind('.');
    std::string base = dot == std::string::npos ? full : full.substr(dot + 1);
    for (size_t i = 0; i < sizeof special / sizeof *special; i++)
        if (strcasecmp(base.c_str(), special[i]) == 0)
            return (int)i;
    return 1000;
}

struct Channel {
    std::string name, layer;
    Imf::PixelType type;
    int rank, order;
};

/* The common pipe and benchmark case read without OpenEXR's scanline
 * machinery, which converts every sample through a call of its own (49
 * instructions a sample: 0.3 GB/s): a single-part, uncompressed scanline
 * file of half and float channels is one line a chunk, each line its
 * channels one after the other in file order, little-endian. Its line
 * offset table (at table_at) and every chunk's header are checked first;
 * then the lines are copied straight into img's interleaved rows by
 * threads (a band of rows each). False, with img untouched, when the file
 * is not of that kind or any offset or chunk header is not exactly what
 * OpenEXR itself writes: OpenEXR then reads it (and handles damage). */
/* W pixels of N float channels into an interleaved row: channel f's
 * little-endian samples at p[f] go to channel d[f]. */
template <size_t N>
void copy_pixels(float *row, const unsigned char *const p[], const size_t d[], size_t W)
{
    for (size_t x = 0; x < W; x++, row += N)
        for (size_t f = 0; f < N; f++) {
            uint32_t b = wp__get32(p[f] + 4 * x);
            std::memcpy(row + d[f], &b, 4);
        }
}

bool read_uncompressed(const unsigned char *data, size_t size, size_t table_at,
                       const Imf::Header &h, const std::vector<Channel> &ch, wp_image *img)
{
    if (h.compression() != Imf::NO_COMPRESSION || h.hasTileDescription())
        return false;
    const Imath::Box2i dw = h.dataWindow();
    const size_t W = (size_t)img->width, H = (size_t)img->height, C = ch.size();
    struct Src {
        size_t at;   /* byte offset of the channel's samples within a line */
        bool half;
        size_t dst;  /* its channel in img */
    };
    std::vector<Src> src(C);
    size_t line = 0;
    for (size_t f = 0; f < C; f++) { /* ch is in our order; o.order is the file's */
        size_t c = 0;
        while (ch[c].order != (int)f)
            c++;
        if (ch[c].type != Imf::HALF && ch[c].type != Imf::FLOAT)
            return false;
        src[f] = {line, ch[c].type == Imf::HALF, c};
        line += W * (ch[c].type == Imf::HALF ? 2 : 4);
    }
    if (table_at > size || H > (size - table_at) / 8)
        return false;
    std::vector<const unsigned char *> rows(H);
    for (size_t i = 0; i < H; i++) {
        uint64_t off = wp__get64(data + table_at + 8 * i);
        if (off < table_at + 8 * H || off > size || size - off < 8 || size - off - 8 < line)
            return false;
        int32_t y = (int32_t)wp__get32(data + off), n = (int32_t)wp__get32(data + off + 4);
        if ((int64_t)y != (int64_t)dw.min.y + (int64_t)i || n < 0 || (size_t)n != line)
            return false;
        rows[i] = data + off + 8;
    }
    bool all_float = true;
    for (const Src &s : src)
        all_float = all_float && !s.half;
    auto band = [&](size_t y0, size_t y1) {
        for (size_t y = y0; y < y1; y++) {
            float *row = wp_image_pixel(img, 0, (int)y);
            if (all_float && (C == 3 || C == 4)) { /* RGB(A): a pixel at a time */
                const unsigned char *p[4];
                size_t d[4];
                for (size_t f = 0; f < C; f++)
                    p[f] = rows[y] + src[f].at, d[f] = src[f].dst;
                if (C == 3)
                    copy_pixels<3>(row, p, d, W);
                else
                    copy_pixels<4>(row, p, d, W);
                continue;
            }
            for (const Src &s : src) {
                const unsigned char *p = rows[y] + s.at;
                float *d = wp_image_pixel(img, 0, (int)y) + s.dst;
                if (s.half)
                    for (size_t x = 0; x < W; x++, p += 2, d += C) {
                        half v;
                        v.setBits((unsigned short)(p[0] | p[1] << 8));
                        *d = v;
                    }
                else
                    for (size_t x = 0; x < W; x++, p += 4, d += C) {
                        uint32_t b = wp__get32(p);
                        std::memcpy(d, &b, 4);
                    }
            }
        }
    };
    unsigned n = std::thread::hardware_concurrency();
    size_t threads = std::min<size_t>(std::max(1u, std::min(n, 64u)), (H + 63) / 64);
    std::vector<std::thread> pool;
    size_t per = (H + threads - 1) / threads;
    try {
        for (size_t t = 1; t < threads; t++)
            pool.emplace_back(band, std::min(H, t * per), std::min(H, (t + 1) * per));
    } catch (const std::system_error &) {
        /* no more threads: this one does the rest */
        for (size_t t = pool.size() + 1; t < threads; t++)
            band(std::min(H, t * per), std::min(H, (t + 1) * per));
    }
    band(0, std::min(H, per));
    for (std::thread &t : pool)
        t.join();
    return true;
}

wp_status read_exr(wp_image **out, const unsigned char *data, size_t size,
                   const wp_read_options &opt, const char *name, wp_error *err)
{
    init_threads();
    MemIStream is(data, size, name);
    Imf::Header h;
    int version = 0;
    size_t table_at = SIZE_MAX; /* the line offset table of a single-part file */
    try {
        int magic;
        is.read(reinterpret_cast<char *>(&magic), 4);
        is.read(reinterpret_cast<char *>(&version), 4);
        if (!Imf::isImfMagic(reinterpret_cast<const char *>(&magic)) ||
            !Imf::supportsFlags(Imf::getFlags(version)))
            return wp_error_set(err, WP_ERR_DATA, "%s: not an OpenEXR file this library reads",
                                name);
        if (Imf::isNonImage(version))
            return wp_error_set(err, WP_ERR_DATA, "%s: deep OpenEXR files are not supported",
                                name);
        h.readFrom(is, version);
        if (!Imf::isMultiPart(version))
            table_at = (size_t)is.tellg();
    } catch (const std::exception &e) {
        return wp_error_set(err, WP_ERR_DATA, "%s: damaged OpenEXR header: %s", name, e.what());
    }
    const Imath::Box2i dw = h.dataWindow();
    long long w = (long long)dw.max.x - dw.min.x + 1, ht = (long long)dw.max.y - dw.min.y + 1;
    std::vector<Channel> ch;
    for (auto i = h.channels().begin(); i != h.channels().end(); ++i) {
        std::string n = i.name();
        if (i.channel().xSampling != 1 || i.channel().ySampling != 1)
            return wp_error_set(err, WP_ERR_DATA, "%s: channel %s is subsampled (not supported)",
                                name, n.c_str());
        size_t dot = n.rfind('.');
        ch.push_back({n, dot == std::string::npos ? "" : n.substr(0, dot), i.channel().type,
                      channel_rank(n), (int)ch.size()});
    }
    if (h.hasTileDescription()) {
        /* OpenEXR allocates a tile offset table before reading a pixel:
         * every tile costs at least its 8-byte offset in the file. */
        const Imf::TileDescription &td = h.tileDescription();
        if (td.xSize < 1 || td.ySize < 1 || td.xSize > (1u << 20) || td.ySize > (1u << 20))
            return wp_error_set(err, WP_ERR_DATA, "%s: damaged OpenEXR header: tiles of %u×%u",
                                name, td.xSize, td.ySize);
        double tiles = std::ceil((double)w / td.xSize) * std::ceil((double)ht / td.ySize);
        if (tiles * 8 > (double)size)
            return wp_error_set(err, WP_ERR_DATA,
                                "%s: header claims %.0f tiles in a file of only %zu bytes", name,
                                tiles, size);
    }
    wp_status s = wp__io_check_header(
        w > INT32_MAX || w < 0 ? 0 : (int)w, ht > INT32_MAX || ht < 0 ? 0 : (int)ht, 1,
        (int)std::min<size_t>(ch.size(), 1000),
        max_pixels_per_byte(h.compression()), size, &opt, name, err);
    if (s != WP_OK)
        return s;
    std::stable_sort(ch.begin(), ch.end(), [](const Channel &a, const Channel &b) {
        if (a.layer != b.layer)
            return a.layer < b.layer;
        return a.rank < b.rank;
    });

    wp_image *img = nullptr;
    const int C = (int)ch.size();
    if ((s = wp_image_create_padded(&img, (int)w, (int)ht, C, WP_IMAGE_PAD, err)) != WP_OK)
        return wp_error_prefix(err, name);
    bool any_wide = false;
    for (int c = 0; c < C; c++)
        any_wide = any_wide || ch[c].type != Imf::HALF;
    try {
        if (!read_uncompressed(data, size, table_at, h, ch, img)) {
            Imf::FrameBuffer fb;
            for (int c = 0; c < C; c++)
                fb.insert(ch[c].name, Imf::Slice::Make(Imf::FLOAT, img->data + c, dw,
                                                       sizeof(float) * (size_t)C,
                                                       sizeof(float) * img->stride));
            is.seekg(0);
            Imf::InputFile in(is);
            in.setFrameBuffer(fb);
            in.readPixels(dw.min.y, dw.max.y);
        }
    } catch (const std::bad_alloc &) {
        wp_image_destroy(img);
        throw;
    } catch (const std::exception &e) {
        wp_image_destroy(img);
        return wp_error_set(err, WP_ERR_DATA, "%s: damaged image data: %s", name, e.what());
    }
    img->type = any_wide ? WP_TYPE_FLOAT : WP_TYPE_HALF;
    img->alpha = -1;
    for (int c = 0; c < C; c++) {
        std::snprintf(img->chname[c], WP_CHANNEL_NAME_SIZE, "%s", ch[c].name.c_str());
        if (img->alpha < 0 && ch[c].layer.empty() &&
            (ch[c].name == "A" || ch[c].name == "Alpha"))
            img->alpha = c;
        if (ch[c].type == Imf::UINT) /* normalised, as OpenImageIO did */
            for (int y = 0; y < img->height; y++)
                for (int x = 0; x < img->width; x++)
                    wp_image_pixel(img, x, y)[c] *= (float)(1.0 / 4294967295.0);
    }
    const char *cs = "linear";
    if (auto *a = h.findTypedAttribute<Imf::StringAttribute>("oiio:ColorSpace"))
        if (!a->value().empty() && strcasecmp(a->value().c_str(), "linear") != 0 &&
            strcasecmp(a->value().c_str(), "scene_linear") != 0)
            cs = a->value().c_str();
    std::snprintf(img->colorspace, sizeof img->colorspace, "%s", cs);

    const char *envmap = nullptr;
    if (auto *a = h.findTypedAttribute<Imf::EnvmapAttribute>("envmap"))
        envmap = a->value() == Imf::ENVMAP_LATLONG ? "latlong"
                 : a->value() == Imf::ENVMAP_CUBE  ? "cube"
                                                   : nullptr;
    else if (auto *t = h.findTypedAttribute<Imf::StringAttribute>("textureformat"))
        envmap = strcasecmp(t->value().c_str(), "LatLong Environment") == 0   ? "latlong"
                 : strcasecmp(t->value().c_str(), "CubeFace Environment") == 0 ? "cube"
                                                                               : nullptr;
    if (envmap && (s = wp_meta_set(&img->meta, "envmap", envmap, err)) != WP_OK) {
        wp_image_destroy(img);
        return wp_error_prefix(err, name);
    }
    for (auto i = h.begin(); i != h.end(); ++i) {
        if (std::strncmp(i.name(), "worldproj:", 10) != 0)
            continue;
        auto *a = dynamic_cast<const Imf::StringAttribute *>(&i.attribute());
        if (a && (s = wp_meta_set(&img->meta, i.name(), a->value().c_str(), err)) != WP_OK) {
            wp_image_destroy(img);
            return wp_error_prefix(err, name);
        }
    }
    *out = img;
    return WP_OK;
}

/* ---- writing ---------------------------------------------------------- */

bool compression(const char *name, Imf::Compression *c)
{
    static const struct {
        const char *name;
        Imf::Compression c;
    } table[] = {{"none", Imf::NO_COMPRESSION},   {"rle", Imf::RLE_COMPRESSION},
                 {"zips", Imf::ZIPS_COMPRESSION}, {"zip", Imf::ZIP_COMPRESSION},
                 {"piz", Imf::PIZ_COMPRESSION},   {"pxr24", Imf::PXR24_COMPRESSION},
                 {"b44", Imf::B44_COMPRESSION},   {"b44a", Imf::B44A_COMPRESSION},
                 {"dwaa", Imf::DWAA_COMPRESSION}, {"dwab", Imf::DWAB_COMPRESSION}};
    for (const auto &t : table)
        if (strcasecmp(name, t.name) == 0) {
            *c = t.c;
            return true;
        }
    return false;
}

Imf::PixelType pixel_type(const wp_image *img, const wp_write_options &opt)
{
    return wp__exr_type(opt.type ? opt.type : img->type) == WP_TYPE_HALF ? Imf::HALF
                                                                          : Imf::FLOAT;
}

/* Channel c's name in the file: its own, or "C<c>" for an unnamed one or
 * a duplicate (OpenEXR would merge those). */
const char *channel_name(const wp_image *img, int c, char def[16])
{
    const char *n = img->chname[c];
    bool dup = !n[0];
    for (int k = 0; k < c && !dup; k++)
        dup = std::strcmp(img->chname[k], n) == 0;
    if (!dup)
        return n;
    std::snprintf(def, 16, "C%d", c);
    return def;
}

/* Rows of packed samples in the file's pixel type (OpenEXR converts
 * types when reading but not when writing), clamped and finite. */
class PackedRows {
  public:
    PackedRows(const wp_image *img, Imf::PixelType type, size_t rows)
        : img_(img), type_(type), row_((size_t)img->width * (size_t)img->channels),
          f_(row_ * rows), h_(type == Imf::HALF ? row_ * rows : 0) {}

    /* Fills the buffer with rows y0 … y1 − 1 of im (img or a level of it). */
    void fill(const wp_image *im, int y0, int y1)
    {
        size_t row = (size_t)im->width * (size_t)im->channels;
        float lim = type_ == Imf::HALF ? 65504.0f : FLT_MAX;
        for (int y = y0; y < y1; y++) {
            float *d = f_.data() + row * (size_t)(y - y0);
            wp__clamp_finite(d, wp_image_pixel(im, 0, y), row, lim);
            if (type_ == Imf::HALF) {
                half *o = h_.data() + row * (size_t)(y - y0);
                for (size_t i = 0; i < row; i++)
                    o[i] = half(d[i]);
            }
        }
    }

    /* Slices over the buffer, whose first row is row origin.y of a level
     * width pixels wide. */
    Imf::FrameBuffer frame(Imath::V2i origin, int width, int rows) const
    {
        Imf::FrameBuffer fb;
        const size_t C = (size_t)img_->channels, size = type_ == Imf::HALF ? 2 : 4;
        const char *base = type_ == Imf::HALF ? reinterpret_cast<const char *>(h_.data())
                                              : reinterpret_cast<const char *>(f_.data());
        for (int c = 0; c < img_->channels; c++) {
            char def[16];
            fb.insert(channel_name(img_, c, def),
                      Imf::Slice::Make(type_, base + size * (size_t)c, origin, width, rows,
                                       size * C, size * C * (size_t)width));
        }
        return fb;
    }

  private:
    const wp_image *img_;
    Imf::PixelType type_;
    size_t row_;
    std::vector<float> f_;
    std::vector<half> h_;
};

/* The header for img at w × h (a level of a mip-map may differ from img's
 * size): channels, compression, envmap and worldproj:* attributes. */
wp_status make_header(Imf::Header &h, const wp_image *img, const wp_write_options &opt,
                      bool pipe, bool tiled, const char *name, wp_error *err)
{
    /* ZIP by default (written here, tests/bench/results-perf2.md): on
     * resampled float panoramas, what the tools write, 10–20 % smaller
     * than uncompressed, PIZ 9 % smaller still but written with 1.5 times
     * the CPU time (a 6 × 1024² cube: ZIP 0.69 s, PIZ 1.05 s, none
     * 0.04 s); on half data the two are within 5 %. Tiled mip-maps,
     * which OpenEXR writes (with zlib, three times PIZ's time), PIZ. */
    Imf::Compression comp = pipe    ? Imf::NO_COMPRESSION
                            : tiled ? Imf::PIZ_COMPRESSION
                                    : Imf::ZIP_COMPRESSION;
    if (opt.compression && !compression(opt.compression, &comp))
        return wp_error_set(err, WP_ERR_USAGE,
                            "%s: unknown EXR compression '%s' (none, rle, zips, zip, piz, "
                            "pxr24, b44, b44a, dwaa, dwab)",
                            name, opt.compression);
    h.compression() = comp;
    /* For the zip OpenEXR writes (tiled mip-maps), zlib's fastest level:
     * a file 4 % larger than OpenEXR's default (4) is written in 0.7 of
     * the time (a 6 × 1024² strip of halves). */
    h.zipCompressionLevel() = 1;
    Imf::PixelType t = pixel_type(img, opt);
    for (int c = 0; c < img->channels; c++) {
        char def[16];
        h.channels().insert(channel_name(img, c, def), Imf::Channel(t));
    }
    const char *envmap = wp_meta_get(&img->meta, "envmap");
    if (envmap && std::strcmp(envmap, "latlong") == 0) {
        Imf::addEnvmap(h, Imf::ENVMAP_LATLONG);
        h.insert("textureformat", Imf::StringAttribute("LatLong Environment"));
    } else if (envmap && std::strcmp(envmap, "cube") == 0) {
        Imf::addEnvmap(h, Imf::ENVMAP_CUBE);
        h.insert("textureformat", Imf::StringAttribute("CubeFace Environment"));
    }
    for (int i = 0; i < img->meta.count; i++)
        if (std::strncmp(img->meta.attr[i].name, "worldproj:", 10) == 0)
            h.insert(img->meta.attr[i].name, Imf::StringAttribute(img->meta.attr[i].value));
    return WP_OK;
}

wp_status io_failure(const FdOStream &os, const std::exception &e, const char *name,
                     wp_error *err)
{
    if (os.error())
        return wp__write_failed(err, name, os.error());
    if (dynamic_cast<const std::bad_alloc *>(&e))
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    return wp_error_set(err, WP_ERR_IO, "%s: %s", name, e.what());
}

/* Uncompressed scanline output without OpenEXR's per-sample copies and
 * the band of clamped rows: the header as OpenEXR writes it (magic,
 * version, attributes), the line offset table (every line's size is
 * known, so every offset), then each line's channels in the file's
 * (alphabetical) order, clamped and converted by threads that each pack a
 * range of rows and write them at their offsets. The bytes are those
 * OpenEXR writes for the same header and pixels (test_exr_read). */
/* NaN as 0, the rest within ±lim (wp__clamp_finite's rule), branch-free. */
inline float clamp(float v, float lim)
{
    v = v == v ? v : 0.0f;
    return std::min(std::max(v, -lim), lim);
}

constexpr bool little_endian()
{
    return __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
}

/* A line of W pixels of N float channels from an interleaved row: file
 * channel f (img's channel order[f]) at o + 4·W·f, clamped. */
template <size_t N>
void pack_floats(unsigned char *o, const float *row, const int *order, size_t W, float lim)
{
    float *d[N];
    for (size_t f = 0; f < N; f++)
        d[f] = reinterpret_cast<float *>(o + 4 * W * f);
    for (size_t x = 0; x < W; x++, row += N)
        for (size_t f = 0; f < N; f++) {
            float v = clamp(row[order[f]], lim);
            std::memcpy(d[f] + x, &v, 4);
        }
}

/* The file's magic number, version and header, written; returns img's
 * channel of each file channel (the file's alphabetical order). */
std::vector<int> write_start(const wp_image *img, const Imf::Header &h, FdOStream &os)
{
    h.sanityCheck();
    int version = Imf::EXR_VERSION;
    for (auto i = h.begin(); i != h.end(); ++i)
        if (std::strlen(i.name()) > 31 || std::strlen(i.attribute().typeName()) > 31)
            version |= Imf::LONG_NAMES_FLAG;
    std::vector<int> order;
    for (auto i = h.channels().begin(); i != h.channels().end(); ++i) {
        if (std::strlen(i.name()) > 31)
            version |= Imf::LONG_NAMES_FLAG;
        for (int c = 0; c < img->channels; c++) {
            char def[16];
            if (std::strcmp(channel_name(img, c, def), i.name()) == 0)
                order.push_back(c);
        }
    }
    if (order.size() != (size_t)img->channels)
        throw Iex::ArgExc("channel names do not match the header");
    unsigned char head[8];
    wp__put32(head, (uint32_t)Imf::MAGIC);
    wp__put32(head + 4, (uint32_t)version);
    os.write(reinterpret_cast<const char *>(head), 8);
    h.writeTo(os);
    return order;
}

/* Line y of img as the file stores it at o: each file channel's W samples
 * (S bytes each, little-endian) in turn, clamped. */
void pack_line(unsigned char *o, const wp_image *img, int y, const std::vector<int> &order,
               size_t S)
{
    const size_t W = (size_t)img->width, C = (size_t)img->channels;
    const float lim = S == 2 ? 65504.0f : FLT_MAX;
    const float *row = wp_image_pixel(img, 0, y);
    if (S == 4 && little_endian() && (C == 3 || C == 4)) {
        if (C == 3)
            pack_floats<3>(o, row, order.data(), W, lim);
        else
            pack_floats<4>(o, row, order.data(), W, lim);
        return;
    }
    for (size_t f = 0; f < order.size(); f++, o += W * S) {
        const float *p = row + order[f];
        if (S == 2)
            for (size_t x = 0; x < W; x++, p += C)
                wp__put16(o + 2 * x, half(clamp(*p, lim)).bits());
        else if (little_endian())
            for (size_t x = 0; x < W; x++, p += C) {
                float v = clamp(*p, lim);
                std::memcpy(o + 4 * x, &v, 4);
            }
        else
            for (size_t x = 0; x < W; x++, p += C) {
                float v = clamp(*p, lim);
                uint32_t u;
                std::memcpy(&u, &v, 4);
                wp__put32(o + 4 * x, u);
            }
    }
}

/* Runs work(0) … work(n − 1) on up to one thread a core, this one
 * included (alone when no thread can be started). */
template <typename F> void on_threads(size_t n, F work)
{
    unsigned cores = std::thread::hardware_concurrency();
    size_t threads = std::min<size_t>(std::max(1u, std::min(cores, 64u)), n);
    std::vector<std::thread> pool;
    try {
        for (size_t t = 1; t < threads; t++)
            pool.emplace_back(work, t);
    } catch (const std::system_error &) {
        /* fewer threads: the work is shared among those there are */
    }
    work(0);
    for (std::thread &th : pool)
        th.join();
}

void write_uncompressed(const wp_image *img, const Imf::Header &h, Imf::PixelType type,
                        FdOStream &os)
{
    const std::vector<int> order = write_start(img, h, os);
    const size_t W = (size_t)img->width, H = (size_t)img->height, S = type == Imf::HALF ? 2 : 4;
    const uint64_t table = os.tellp(), first = table + 8 * (uint64_t)H;
    const size_t line = W * S * order.size(), chunk = line + 8;
    if (!os.extend((size_t)(first + chunk * H)))
        throw std::bad_alloc();
    {
        std::vector<unsigned char> t(8 * H);
        for (size_t y = 0; y < H; y++)
            wp__put64(t.data() + 8 * y, first + chunk * y);
        if (H && !os.put_at(table, t.data(), t.size()))
            throw Iex::IoExc("write failed");
    }
    std::atomic<bool> failed{false};
    /* Bands of up to 1 MiB of chunks, taken in turn by the threads, each
     * packed and written at its offset. */
    const size_t rows = std::max<size_t>(1, ((size_t)1 << 20) / chunk);
    const size_t bands = (H + rows - 1) / rows;
    std::atomic<size_t> next{0};
    on_threads(bands, [&](size_t) {
        std::vector<unsigned char> buf(chunk * std::min(rows, H));
        for (size_t i; !failed && (i = next++) < bands;) {
            size_t a = i * rows, b = std::min(H, a + rows);
            for (size_t y = a; y < b; y++) {
                unsigned char *o = buf.data() + chunk * (y - a);
                wp__put32(o, (uint32_t)y);
                wp__put32(o + 4, (uint32_t)line);
                pack_line(o + 8, img, (int)y, order, S);
            }
            if (!os.put_at(first + chunk * a, buf.data(), chunk * (b - a)))
                failed = true;
        }
    });
    if (failed) {
        os.record(os.put_error());
        throw Iex::IoExc("write failed");
    }
}

/* OpenEXR's ZIP (16 lines a chunk) and ZIPS (one line) compression
 * written here, chunks compressed by threads with libdeflate: OpenEXR
 * 3.1 compresses with zlib, several times slower, and its C++ writer
 * copies every sample through a call of its own. A chunk's bytes are its
 * lines packed as uncompressed, then (the format's fixed transform, see
 * OpenEXR's "ZIP compression" in its file layout document) split into
 * the bytes at even and at odd offsets, the odd ones after the even,
 * each byte replaced by its difference from the one before plus 128
 * (mod 256), and that deflated in a zlib stream. A chunk that does not
 * shrink is stored as it was packed, as OpenEXR does (readers tell by its
 * size). Chunks are written in order, each as soon as those before it
 * are, so that the file is what a sequential writer makes. */
void write_zip(const wp_image *img, const Imf::Header &h, Imf::PixelType type, FdOStream &os)
{
    const std::vector<int> order = write_start(img, h, os);
    const size_t W = (size_t)img->width, H = (size_t)img->height, S = type == Imf::HALF ? 2 : 4;
    const size_t per = h.compression() == Imf::ZIPS_COMPRESSION ? 1 : 16;
    const size_t chunks = (H + per - 1) / per, line = W * S * order.size();
    const uint64_t table = os.tellp();
    std::vector<unsigned char> offsets(8 * chunks);
    uint64_t pos = table + offsets.size();
    if (!os.extend((size_t)pos))
        throw std::bad_alloc();
    std::mutex m;
    std::condition_variable turn_cv;
    size_t turn = 0; /* the chunk to be written next */
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false}, no_memory{false};
    on_threads(chunks, [&](size_t) {
        /* libdeflate's fastest level: on resampled float panoramas its
         * files are 1 % larger than at level 6, written in 0.7 of the
         * time (tests/bench/exr_speed). */
        libdeflate_compressor *z = libdeflate_alloc_compressor(1);
        std::vector<unsigned char> raw, split, out;
        try {
            raw.resize(8 + line * per);
            split.resize(line * per);
            out.resize(8 + (z ? libdeflate_zlib_compress_bound(z, line * per) : 0));
        } catch (const std::bad_alloc &) {
            libdeflate_free_compressor(z);
            z = nullptr;
        }
        if (!z) {
            no_memory = failed = true;
            std::lock_guard<std::mutex> l(m);
            turn_cv.notify_all();
            return;
        }
        for (size_t i; !failed && (i = next++) < chunks;) {
            const size_t y0 = i * per, y1 = std::min(H, y0 + per), n = line * (y1 - y0);
            for (size_t y = y0; y < y1; y++)
                pack_line(raw.data() + 8 + line * (y - y0), img, (int)y, order, S);
            /* The split and the differences in one pass: the even half
             * is r0, r2 − r0, r4 − r2 …, the odd half starts from the
             * last even byte. */
            const unsigned char *r = raw.data() + 8;
            unsigned char *even = split.data(), *odd = split.data() + (n + 1) / 2;
            const size_t ne = (n + 1) / 2, no = n / 2;
            even[0] = r[0];
            for (size_t j = 1; j < ne; j++)
                even[j] = (unsigned char)(r[2 * j] - r[2 * j - 2] + 128);
            if (no)
                odd[0] = (unsigned char)(r[1] - r[2 * ne - 2] + 128);
            for (size_t j = 1; j < no; j++)
                odd[j] = (unsigned char)(r[2 * j + 1] - r[2 * j - 1] + 128);
            size_t size = libdeflate_zlib_compress(z, split.data(), n, out.data() + 8,
                                                   out.size() - 8);
            unsigned char *c = out.data();
            if (size == 0 || size >= n)
                c = raw.data(), size = n;
            wp__put32(c, (uint32_t)(h.dataWindow().min.y + (int)y0));
            wp__put32(c + 4, (uint32_t)size);
            std::unique_lock<std::mutex> l(m);
            turn_cv.wait(l, [&] { return turn == i || failed; });
            if (failed)
                break;
            wp__put64(offsets.data() + 8 * i, pos);
            if (!os.extend((size_t)(pos + 8 + size)))
                no_memory = failed = true;
            else if (!os.put_at(pos, c, 8 + size))
                failed = true;
            pos += 8 + size;
            turn++;
            turn_cv.notify_all();
        }
        libdeflate_free_compressor(z);
    });
    if (no_memory)
        throw std::bad_alloc();
    if (failed || (chunks && !os.put_at(table, offsets.data(), offsets.size()))) {
        os.record(os.put_error());
        throw Iex::IoExc("write failed");
    }
    os.seekp(pos);
}

} // namespace

extern "C" {

wp_pixeltype wp__exr_type(wp_pixeltype want)
{
    return want == WP_TYPE_UINT8 || want == WP_TYPE_HALF ? WP_TYPE_HALF : WP_TYPE_FLOAT;
}

wp_status wp__exr_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err)
{
    *out = nullptr;
    try {
        return read_exr(out, data, size, *opt, name, err);
    } catch (const std::bad_alloc &) {
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    } catch (const std::exception &e) {
        return wp_error_set(err, WP_ERR_DATA, "%s: %s", name, e.what());
    }
}

wp_status wp__exr_write(const wp_image *img, const wp_write_options *opt, bool pipe, int fd,
                        const char *name, wp_error *err)
{
    init_threads();
    FdOStream os(pipe ? -1 : fd);
    try {
        Imf::Header h(img->width, img->height);
        wp_status s = make_header(h, img, *opt, pipe, false, name, err);
        if (s != WP_OK)
            return s;
        if (h.compression() == Imf::NO_COMPRESSION || h.compression() == Imf::ZIP_COMPRESSION ||
            h.compression() == Imf::ZIPS_COMPRESSION) {
            if (h.compression() == Imf::NO_COMPRESSION)
                write_uncompressed(img, h, pixel_type(img, *opt), os);
            else
                write_zip(img, h, pixel_type(img, *opt), os);
            return pipe ? wp__write_bytes(fd, os.bytes().data, os.bytes().size, name, err)
                        : WP_OK;
        }
        const size_t row = (size_t)img->width * (size_t)img->channels;
        /* Bands of at least 64 rows keep OpenEXR's threaded compression
         * busy; 8 MiB bounds the copy. */
        size_t band = std::max<size_t>(64, ((size_t)8 << 20) / (row * sizeof(float) + 1));
        band = std::min(band, (size_t)img->height);
        PackedRows buf(img, pixel_type(img, *opt), band);
        /* A pipe's file is held in memory: its uncompressed size (the
         * pixels, each row's 8-byte chunk header and offset, and room for
         * the header) is an upper bound that saves the copies of growing. */
        size_t sample = pixel_type(img, *opt) == Imf::HALF ? 2 : 4;
        os.reserve((size_t)img->height * (row * sample + 16) + ((size_t)64 << 10));
        Imf::OutputFile of(os, h);
        for (int y0 = 0; y0 < img->height; y0 += (int)band) {
            int y1 = std::min(img->height, y0 + (int)band);
            buf.fill(img, y0, y1);
            of.setFrameBuffer(buf.frame(Imath::V2i(0, y0), img->width, y1 - y0));
            of.writePixels(y1 - y0);
        }
    } catch (const std::exception &e) {
        return io_failure(os, e, name, err);
    }
    return pipe ? wp__write_bytes(fd, os.bytes().data, os.bytes().size, name, err) : WP_OK;
}

wp_status wp__exr_write_mipmap(wp_image *const all[], size_t n, const wp_write_options *opt,
                               int fd, const char *name, wp_error *err)
{
    init_threads();
    FdOStream os(fd);
    try {
        const wp_image *top = all[0];
        Imf::Header h(top->width, top->height);
        const char *e = wp_meta_get(&top->meta, "envmap");
        if (e && std::strcmp(e, "cube") == 0) /* the N × N face OpenImageIO expects */
            h.displayWindow() = Imath::Box2i(Imath::V2i(0, 0),
                                             Imath::V2i(top->width - 1, top->width - 1));
        wp_status s = make_header(h, top, *opt, false, true, name, err);
        if (s != WP_OK)
            return s;
        h.setTileDescription(Imf::TileDescription(64, 64, Imf::MIPMAP_LEVELS, Imf::ROUND_DOWN));
        Imf::TiledOutputFile of(os, h);
        if ((size_t)of.numLevels() != n)
            return wp_error_set(err, WP_ERR_INTERNAL, "%s: %zu levels for OpenEXR's %d", name,
                                n, of.numLevels());
        const Imf::PixelType type = pixel_type(top, *opt);
        for (size_t l = 0; l < n; l++) {
            const wp_image *im = all[l];
            if (im->width != of.levelWidth((int)l) || im->height != of.levelHeight((int)l))
                return wp_error_set(err, WP_ERR_INTERNAL, "%s: level %zu is %d×%d, not %d×%d",
                                    name, l, im->width, im->height, of.levelWidth((int)l),
                                    of.levelHeight((int)l));
            PackedRows px(im, type, (size_t)im->height);
            px.fill(im, 0, im->height);
            of.setFrameBuffer(px.frame(Imath::V2i(0, 0), im->width, im->height));
            of.writeTiles(0, of.numXTiles((int)l) - 1, 0, of.numYTiles((int)l) - 1, (int)l);
        }
    } catch (const std::exception &e) {
        return io_failure(os, e, name, err);
    }
    return WP_OK;
}

} // extern "C"
