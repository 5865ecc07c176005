// test_exr_read.cpp — the direct copies of uncompressed EXR files
// (libproj/io/io_exr.cpp: read_uncompressed, write_uncompressed) against
// OpenEXR's own reader and writer.
//
// Files are written here with OpenEXR itself, uncompressed and with ZIP
// (which the library reads through OpenEXR): half, float and mixed
// channels, several layers, a data window off the origin, both line
// orders, widths of 1 and odd sizes, a single row. Both files must read
// as the same image, every float bit for bit, and as the values written.
// Then the uncompressed file is damaged (an offset, a chunk's line number
// or size, a truncation at every length near its end): each read must
// either give the written values (OpenEXR recovering) or fail with
// WP_ERR_DATA, never anything else.
// Writing: images of half and float type, with NaN, infinities and values
// beyond half's range, unnamed and duplicate channels, metadata with long
// names, written uncompressed to a file and to a pipe's memory, must be
// read by OpenEXR as the clamped values, and OpenEXR writing what it read
// with the header it read must give the same bytes. ZIP and ZIPS, which
// the library compresses itself: read by OpenEXR as the clamped values,
// the offset table and chunks laid out in order, noise stored as it is.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <half.h>
#include <Iex.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <sys/mman.h>
#include <unistd.h>
#include <string>
#include <vector>

#include "io/io_private.h"

extern "C" {
#include "check.h"
}

namespace {

class MemOStream : public Imf::OStream {
  public:
    MemOStream() : Imf::OStream("mem") {}
    void write(const char c[], int n) override
    {
        if (pos_ + (size_t)n > bytes.size())
            bytes.resize(pos_ + (size_t)n);
        std::memcpy(bytes.data() + pos_, c, (size_t)n);
        pos_ += (size_t)n;
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t p) override { pos_ = p; }
    std::vector<unsigned char> bytes;

  private:
    size_t pos_ = 0;
};

struct Case {
    const char *what;
    int x0, y0, w, h;
    std::vector<std::pair<std::string, Imf::PixelType>> ch;
    Imf::LineOrder order;
};

// The value of channel c at (x, y): distinct, exact in half.
float value(int c, int x, int y)
{
    return (float)half((float)(c * 7 + 1) * 0.125f + (float)x * 0.5f - (float)y * 0.25f);
}

std::vector<unsigned char> write(const Case &k, Imf::Compression comp)
{
    Imf::Header h(Imath::Box2i(Imath::V2i(k.x0, k.y0), Imath::V2i(k.x0, k.y0)),
                  Imath::Box2i(Imath::V2i(k.x0, k.y0),
                               Imath::V2i(k.x0 + k.w - 1, k.y0 + k.h - 1)));
    h.compression() = comp;
    h.lineOrder() = k.order;
    const size_t n = (size_t)k.w * (size_t)k.h;
    std::vector<std::vector<float>> f(k.ch.size(), std::vector<float>(n));
    std::vector<std::vector<half>> hv(k.ch.size(), std::vector<half>(n));
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < k.ch.size(); c++) {
        h.channels().insert(k.ch[c].first, Imf::Channel(k.ch[c].second));
        for (int y = 0; y < k.h; y++)
            for (int x = 0; x < k.w; x++) {
                f[c][(size_t)y * k.w + x] = value((int)c, x, y);
                hv[c][(size_t)y * k.w + x] = half(value((int)c, x, y));
            }
        bool isHalf = k.ch[c].second == Imf::HALF;
        char *base = isHalf ? reinterpret_cast<char *>(hv[c].data())
                            : reinterpret_cast<char *>(f[c].data());
        size_t s = isHalf ? 2 : 4;
        fb.insert(k.ch[c].first,
                  Imf::Slice(k.ch[c].second, base - (k.x0 + (ptrdiff_t)k.y0 * k.w) * s, s,
                             s * k.w));
    }
    MemOStream os;
    {
        Imf::OutputFile out(os, h);
        out.setFrameBuffer(fb);
        out.writePixels(k.h);
    }
    return os.bytes;
}

wp_status read(wp_image **img, const std::vector<unsigned char> &b, wp_error *err)
{
    return wp_image_read_memory(img, b.data(), b.size(), "test", nullptr, err);
}

// Channel `name`'s index in img, or -1.
int find(const wp_image *img, const std::string &name)
{
    for (int c = 0; c < img->channels; c++)
        if (name == img->chname[c])
            return c;
    return -1;
}

bool holds_values(const wp_image *img, const Case &k)
{
    if (img->width != k.w || img->height != k.h || img->channels != (int)k.ch.size())
        return false;
    for (size_t c = 0; c < k.ch.size(); c++) {
        int i = find(img, k.ch[c].first);
        if (i < 0)
            return false;
        for (int y = 0; y < k.h; y++)
            for (int x = 0; x < k.w; x++)
                if (wp_image_pixel(img, x, y)[i] != value((int)c, x, y))
                    return false;
    }
    return true;
}

bool same(const wp_image *a, const wp_image *b)
{
    if (a->width != b->width || a->height != b->height || a->channels != b->channels ||
        a->type != b->type || a->alpha != b->alpha)
        return false;
    for (int c = 0; c < a->channels; c++)
        if (std::strcmp(a->chname[c], b->chname[c]) != 0)
            return false;
    for (int y = 0; y < a->height; y++)
        if (std::memcmp(wp_image_pixel(a, 0, y), wp_image_pixel(b, 0, y),
                        sizeof(float) * (size_t)a->width * (size_t)a->channels) != 0)
            return false;
    return true;
}

void check_case(const Case &k)
{
    std::vector<unsigned char> none = write(k, Imf::NO_COMPRESSION),
                               zip = write(k, Imf::ZIP_COMPRESSION);
    wp_image *a = nullptr, *b = nullptr;
    wp_error err;
    CHECK(read(&a, none, &err) == WP_OK, "%s, uncompressed: %s", k.what, err.msg);
    CHECK(read(&b, zip, &err) == WP_OK, "%s, zip: %s", k.what, err.msg);
    if (a && b) {
        CHECK(same(a, b), "%s: uncompressed and zip read differently", k.what);
        CHECK(holds_values(a, k), "%s: not the values written", k.what);
    }
    wp_image_destroy(a);
    wp_image_destroy(b);
}

// Damage at byte `at` (4 bytes set to v) or a truncation to `cut` bytes:
// the written image or WP_ERR_DATA.
void check_damaged(const Case &k)
{
    const std::vector<unsigned char> good = write(k, Imf::NO_COMPRESSION);
    // The offset table follows the header: find it from the first offset's
    // target, the first chunk (y = y0 for increasing order).
    size_t table = 0;
    for (size_t p = 8; p + 8 <= good.size() && !table; p++) {
        uint64_t off = 0;
        std::memcpy(&off, good.data() + p, 8);
        int32_t y = 0;
        if (off + 8 < good.size() && off > p)
            std::memcpy(&y, good.data() + off, 4);
        if (off > p && off + 8 < good.size() && off == p + 8 * (size_t)k.h && y == k.y0)
            table = p;
    }
    CHECK(table > 0, "%s: no offset table found", k.what);
    if (!table)
        return;
    uint64_t first = 0;
    std::memcpy(&first, good.data() + table, 8);
    struct Edit {
        size_t at;
        uint32_t v;
        const char *what;
    } edits[] = {
        {table, 0xffffff00u, "an offset past the end"},
        {table + 8, 3, "an offset into the header"},
        {(size_t)first, (uint32_t)(k.y0 + 1), "a chunk's line number"},
        {(size_t)first + 4, 4, "a chunk's size"},
        {(size_t)first + 4, 0x7fffffffu, "a huge chunk size"},
    };
    for (const Edit &e : edits) {
        std::vector<unsigned char> bad = good;
        std::memcpy(bad.data() + e.at, &e.v, 4);
        wp_image *img = nullptr;
        wp_error err;
        wp_status s = read(&img, bad, &err);
        CHECK(s == WP_ERR_DATA || (s == WP_OK && holds_values(img, k)),
              "%s, %s: status %d %s", k.what, e.what, (int)s, s ? err.msg : "(wrong values)");
        wp_image_destroy(img);
    }
    for (size_t cut = good.size() - std::min<size_t>(good.size() - table, 40);
         cut < good.size(); cut++) {
        std::vector<unsigned char> bad(good.begin(), good.begin() + (ptrdiff_t)cut);
        wp_image *img = nullptr;
        wp_error err;
        wp_status s = read(&img, bad, &err);
        CHECK(s == WP_ERR_DATA || (s == WP_OK && holds_values(img, k)),
              "%s, cut to %zu bytes: status %d", k.what, cut, (int)s);
        wp_image_destroy(img);
    }
}

class MemIStream : public Imf::IStream {
  public:
    explicit MemIStream(const std::vector<unsigned char> &b) : Imf::IStream("mem"), b_(b) {}
    bool read(char c[], int n) override
    {
        if (pos_ + (size_t)n > b_.size())
            throw Iex::InputExc("past the end");
        std::memcpy(c, b_.data() + pos_, (size_t)n);
        pos_ += (size_t)n;
        return pos_ < b_.size();
    }
    uint64_t tellg() override { return pos_; }
    void seekg(uint64_t p) override { pos_ = p; }

  private:
    const std::vector<unsigned char> &b_;
    size_t pos_ = 0;
};

// img written by the library with compression comp, to a file or a pipe.
std::vector<unsigned char> lib_write(const wp_image *img, wp_pixeltype type, bool pipe,
                                     const char *comp)
{
    wp_write_options opt;
    wp_write_options_init(&opt);
    opt.type = type;
    opt.compression = comp;
    int fd = memfd_create("exr", 0);
    wp_error err;
    wp_status s = wp__exr_write(img, &opt, pipe, fd, "test", &err);
    CHECK(s == WP_OK, "write: %s", err.msg);
    std::vector<unsigned char> b((size_t)lseek(fd, 0, SEEK_END));
    if (!b.empty() && pread(fd, b.data(), b.size(), 0) != (ssize_t)b.size())
        b.clear();
    close(fd);
    return b;
}

// The chunks of a scanline file of h lines, per lines each, as the offset
// table after the header gives them: in order, one after the other from
// the table's end to the file's end, each the line its place says, of a
// size no larger than the uncompressed size (line bytes a line). Returns
// how many are stored uncompressed (exactly that size), or -1.
int check_chunks(const std::vector<unsigned char> &b, int h, int per, size_t line,
                 const char *what)
{
    try {
        MemIStream is(b);
        char head[8];
        is.read(head, 8);
        int version;
        std::memcpy(&version, head + 4, 4);
        Imf::Header hd;
        hd.readFrom(is, version);
        const size_t n = (size_t)(h + per - 1) / (size_t)per, table = (size_t)is.tellg();
        size_t at = table + 8 * n;
        int raw = 0;
        for (size_t i = 0; i < n; i++) {
            uint64_t off;
            int32_t y, size;
            std::memcpy(&off, b.data() + table + 8 * i, 8);
            CHECK(off == at && at + 8 <= b.size(), "%s: chunk %zu at %llu, not %zu", what, i,
                  (unsigned long long)off, at);
            if (off != at || at + 8 > b.size())
                return -1;
            std::memcpy(&y, b.data() + at, 4);
            std::memcpy(&size, b.data() + at + 4, 4);
            const size_t lines = std::min((size_t)per, (size_t)h - i * (size_t)per);
            CHECK(y == (int)i * per && size > 0 && (size_t)size <= line * lines,
                  "%s: chunk %zu: line %d, %d bytes", what, i, y, size);
            raw += (size_t)size == line * lines;
            at += 8 + (size_t)size;
        }
        CHECK(at == b.size(), "%s: chunks end at %zu of %zu bytes", what, at, b.size());
        return raw;
    } catch (const std::exception &e) {
        CHECK(false, "%s: header: %s", what, e.what());
        return -1;
    }
}

// noise: every sample's bits random (finite), which deflate cannot shrink.
void check_write(int w, int h, int channels, wp_pixeltype type, bool pipe,
                 const char *comp = "none", bool noise = false)
{
    wp_image *img = nullptr;
    wp_error err;
    if (wp_image_create(&img, w, h, channels, &err) != WP_OK)
        return;
    const float odd[] = {NAN, INFINITY, -INFINITY, 1e6f, -7e4f, FLT_MAX, 1e-8f, -0.0f};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < channels; c++)
                wp_image_pixel(img, x, y)[c] = (x + y + c) % 5 == 0
                                                   ? odd[(x * 3 + y + c) % 8]
                                                   : value(c, x, y) * 1.001f;
    uint32_t state = 12345;
    for (int y = 0; y < h && noise; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < channels; c++) {
                state = state * 1664525u + 1013904223u;
                uint32_t bits = (state & 0x807fffffu) | ((state >> 3 & 0x7f) + 64) << 23;
                std::memcpy(&wp_image_pixel(img, x, y)[c], &bits, 4);
            }
    if (channels > 4) {
        std::snprintf(img->chname[1], WP_CHANNEL_NAME_SIZE, "R"); // a duplicate: C1
        img->chname[3][0] = 0;                                     // unnamed: C3
        std::snprintf(img->chname[4], WP_CHANNEL_NAME_SIZE, "diffuse.A");
    }
    wp_meta_set(&img->meta, "envmap", "latlong", &err);
    wp_meta_set(&img->meta, "worldproj:a-rather-long-attribute-name-of-40",
                "a value", &err);
    std::vector<unsigned char> b = lib_write(img, type, pipe, comp);
    char what[128];
    std::snprintf(what, sizeof what, "write %d×%d×%d %s%s, %s%s", w, h, channels,
                  wp_pixeltype_name(type), pipe ? " (pipe)" : "", comp, noise ? ", noise" : "");
    const bool hf = type == WP_TYPE_HALF;
    const bool zip = std::strcmp(comp, "zip") == 0, zips = std::strcmp(comp, "zips") == 0;
    if (zip || zips) {
        int raw = check_chunks(b, h, zip ? 16 : 1, (size_t)w * channels * (hf ? 2 : 4), what);
        const int chunks = zip ? (h + 15) / 16 : h;
        /* random bits stay as they are; of the others some shrink (not
         * a chunk of a few bytes, which deflate's framing outgrows) */
        if (noise && !hf)
            CHECK(raw == chunks, "%s: %d of %d chunks stored uncompressed", what, raw, chunks);
        else if (!noise && (size_t)w * channels * (zip ? 16 : 1) >= 64)
            CHECK(raw >= 0 && raw < chunks, "%s: %d of %d chunks stored uncompressed", what,
                  raw, chunks);
    }
    try {
        MemIStream is(b);
        Imf::InputFile in(is);
        const Imf::Header &hd = in.header();
        CHECK(hd.compression() == (zip    ? Imf::ZIP_COMPRESSION
                                   : zips ? Imf::ZIPS_COMPRESSION
                                          : Imf::NO_COMPRESSION),
              "%s: compression %d", what, (int)hd.compression());
        Imf::FrameBuffer fb;
        std::vector<std::vector<float>> f((size_t)channels, std::vector<float>((size_t)w * h));
        std::vector<std::vector<half>> hv((size_t)channels, std::vector<half>((size_t)w * h));
        int n = 0;
        for (auto i = hd.channels().begin(); i != hd.channels().end(); ++i, n++) {
            CHECK(i.channel().type == (hf ? Imf::HALF : Imf::FLOAT), "%s: %s's type", what,
                  i.name());
            int c = -1;
            for (int k = 0; k < channels; k++) {
                char def[16];
                std::snprintf(def, sizeof def, "C%d", k);
                bool dup = !img->chname[k][0];
                for (int j = 0; j < k && !dup; j++)
                    dup = std::strcmp(img->chname[j], img->chname[k]) == 0;
                if (std::strcmp(dup ? def : img->chname[k], i.name()) == 0)
                    c = k;
            }
            CHECK(c >= 0, "%s: channel %s is none of ours", what, i.name());
            if (c < 0)
                continue;
            fb.insert(i.name(), Imf::Slice(Imf::FLOAT, reinterpret_cast<char *>(f[c].data()),
                                           4, 4 * (size_t)w));
        }
        CHECK(n == channels, "%s: %d channels", what, n);
        in.setFrameBuffer(fb);
        in.readPixels(0, h - 1);
        float lim = hf ? 65504.0f : FLT_MAX;
        int bad = 0;
        for (int c = 0; c < channels; c++)
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++) {
                    float v = wp_image_pixel(img, x, y)[c];
                    v = std::isnan(v) ? 0.0f : v < -lim ? -lim : v > lim ? lim : v;
                    if (hf)
                        v = half(v);
                    float got = f[(size_t)c][(size_t)y * w + x];
                    bad += std::memcmp(&got, &v, 4) != 0;
                    hv[(size_t)c][(size_t)y * w + x] = half(got);
                }
        CHECK(bad == 0, "%s: %d samples not the clamped values", what, bad);
        // OpenEXR writing the same header and pixels.
        Imf::FrameBuffer out;
        n = 0;
        for (auto i = hd.channels().begin(); i != hd.channels().end(); ++i) {
            const Imf::Slice *sl = fb.findSlice(i.name());
            if (!sl)
                continue;
            size_t c = 0;
            while (c < f.size() && reinterpret_cast<char *>(f[c].data()) != sl->base)
                c++;
            if (c == f.size())
                continue;
            out.insert(i.name(),
                       hf ? Imf::Slice(Imf::HALF, reinterpret_cast<char *>(hv[c].data()), 2,
                                       2 * (size_t)w)
                          : Imf::Slice(Imf::FLOAT, reinterpret_cast<char *>(f[c].data()), 4,
                                       4 * (size_t)w));
        }
        if (zip || zips) { /* the bytes are libdeflate's, not zlib's */
            wp_image_destroy(img);
            return;
        }
        MemOStream os;
        {
            Imf::OutputFile of(os, hd);
            of.setFrameBuffer(out);
            of.writePixels(h);
        }
        CHECK(os.bytes == b, "%s: %zu bytes, OpenEXR writes %zu (or others)", what, b.size(),
              os.bytes.size());
    } catch (const std::exception &e) {
        CHECK(false, "%s: OpenEXR: %s", what, e.what());
    }
    wp_image_destroy(img);
}

} // namespace

int main()
{
    const Imf::PixelType H = Imf::HALF, F = Imf::FLOAT;
    const Case cases[] = {
        {"RGB float", 0, 0, 37, 21, {{"R", F}, {"G", F}, {"B", F}}, Imf::INCREASING_Y},
        {"RGBA half", 0, 0, 64, 9, {{"R", H}, {"G", H}, {"B", H}, {"A", H}}, Imf::INCREASING_Y},
        {"mixed, layers, window off the origin", -3, 5, 13, 70,
         {{"A", H}, {"B", F}, {"G", H}, {"R", F}, {"diffuse.R", H}, {"z", F}},
         Imf::INCREASING_Y},
        {"decreasing lines", 2, -4, 9, 300, {{"Y", F}, {"A", H}}, Imf::DECREASING_Y},
        {"one column", 0, 0, 1, 130, {{"R", F}, {"G", F}, {"B", F}}, Imf::INCREASING_Y},
        {"one row", 0, 0, 500, 1, {{"Y", H}}, Imf::INCREASING_Y},
    };
    for (const Case &k : cases)
        check_case(k);
    check_damaged(cases[0]);
    check_damaged(cases[2]);
    for (int pipe = 0; pipe < 2; pipe++) {
        check_write(37, 300, 3, WP_TYPE_FLOAT, pipe);
        check_write(37, 300, 3, WP_TYPE_HALF, pipe);
        check_write(1, 1, 1, WP_TYPE_FLOAT, pipe);
        check_write(200, 3, 6, WP_TYPE_HALF, pipe);
        check_write(5, 1000, 4, WP_TYPE_FLOAT, pipe);
        // ZIP and ZIPS, written here: read by OpenEXR as the clamped values,
        // a last chunk of fewer lines, chunks that do not shrink stored.
        for (const char *comp : {"zip", "zips"}) {
            check_write(37, 300, 3, WP_TYPE_FLOAT, pipe, comp);
            check_write(37, 301, 3, WP_TYPE_HALF, pipe, comp);
            check_write(1, 1, 1, WP_TYPE_FLOAT, pipe, comp);
            check_write(200, 3, 6, WP_TYPE_HALF, pipe, comp);
            check_write(5, 1000, 4, WP_TYPE_FLOAT, pipe, comp);
            check_write(64, 40, 3, WP_TYPE_FLOAT, pipe, comp, true);
            check_write(64, 40, 3, WP_TYPE_HALF, pipe, comp, true);
        }
    }
    return check_finish("test_exr_read");
}
