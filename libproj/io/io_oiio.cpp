/* io_oiio.cpp — the OpenImageIO backend, built as a loadable module
 * (worldproj-oiio.so) so that programs pay for OpenImageIO's hundreds of
 * libraries only when they read or write a format the built-in codecs do
 * not handle. It exports one C symbol, wp__oiio_module (io_private.h).
 *
 * Reading takes bytes in memory, through an IOMemReader proxy, in the
 * format the caller sniffed from them (never a format guessed from a file
 * name, and never every plugin probing the bytes in turn); the caller runs
 * it in a limited child process (io_child.c). The header is checked (size,
 * channel count, and a claimed size absurd for the number of bytes)
 * before any pixel memory is allocated, and every pixel is read as float;
 * an error that OpenImageIO records while decoding (a truncated JPEG)
 * makes the whole read fail.
 *
 * Writing to a pipe encodes into memory first (IOVecOutput proxy) and
 * writes the bytes once complete. Writing to the caller's temporary file
 * goes through FdProxy, a proxy over its descriptor that records the first
 * failed write: several of OpenImageIO's writers (BMP, Targa) ignore
 * failed writes, which on a full disk gave a damaged file and success.
 * Formats whose writers take no proxy (SGI, FITS, ...) are written to the
 * temporary file's name and then read back whole: a file that does not
 * read back as the image's size is a failed write, its cause (a full disk,
 * the file size limit) found from the file system. Samples are clamped to
 * the output type's largest finite value and NaN becomes 0 before
 * conversion.
 *
 * Metadata: OpenImageIO reports the EXR `envmap` attribute as
 * "textureformat" = "LatLong Environment" | "CubeFace Environment", and
 * writes `envmap` when given that "textureformat"; this file translates
 * that to and from meta "envmap" = "latlong" | "cube". "worldproj:*"
 * attributes travel as strings (EXR keeps them; other formats as far as
 * OpenImageIO's writers do, TIFF keeps "textureformat" but not them):
 * TIFF gets them, with GPano for a panorama, in an XMP packet (tag 700)
 * that this file sets after the writer and reads itself (xmp.c).
 * Nothing time-dependent is written (an empty DateTime stops the EXR and
 * TIFF writers stamping the time), so the same image gives the same bytes.
 *
 * Alpha: in memory, colour is associated with (premultiplied by) alpha, as
 * OpenImageIO and EXR keep it; OpenImageIO converts PNG's unassociated
 * alpha both ways.
 *
 * Every exception stops at the entry points at the bottom.
 */
#include "io/io_private.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/thread.h>

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <fcntl.h>
#include <strings.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

namespace {


const int default_max_side = 1 << 20;

/* A header claiming more pixels per byte of a non-tiled file than its
 * codec can reach is refused: it can only be a lie meant to make us
 * allocate. The bounds are the codecs' best cases with a margin: Radiance
 * RLE stores a run of 127 in 2 bytes per component (OpenImageIO reads no
 * old-style runs); deflate stays under 1032:1, so 1-bit PNG under about
 * 8300 pixels a byte; baseline and progressive JPEG spend at least a bit
 * per 8×8 block; OpenEXR's DWA keeps one DC value per 8×8 block and
 * deflates those (about 33000:1 for a constant image). */
double max_pixels_per_byte(const char *format, const ImageSpec &spec)
{
    if (std::strcmp(format, "openexr") == 0) {
        /* OpenEXR says how it compressed: no compression stores at least
         * two bytes a sample, run lengths 128 samples in 2 bytes, B44 a
         * 4×4 block in 3 bytes, the deflate-based ones stay under 1032:1. */
        std::string c = spec.get_string_attribute("compression", "none");
        if (c == "none")
            return 1;
        if (c == "rle")
            return 128;
        if (c == "b44" || c == "b44a")
            return 20;
        if (c == "zip" || c == "zips" || c == "piz" || c == "pxr24")
            return 2100;
        return 1e5;
    }
    if (std::strcmp(format, "hdr") == 0)
        return 100;
    /* TIFF's LZW codes (12 bits) stand for at most 4096 bytes, 1-bit
     * samples 8 pixels a byte; binary PBM is 8 pixels a byte. */
    if (std::strcmp(format, "tiff") == 0)
        return 3e4;
    if (std::strcmp(format, "pnm") == 0 || std::strcmp(format, "dpx") == 0)
        return 10; /* DPX is uncompressed or run-length coded (rarely) */
    if (std::strcmp(format, "png") == 0 || std::strcmp(format, "jpeg") == 0 ||
        std::strcmp(format, "bmp") == 0 || std::strcmp(format, "gif") == 0)
        return 1e4;
    return 1e5;
}

/* libpng's default error handler, which OpenImageIO 2.4 keeps, prints
 * "libpng error: ..." on standard error before OpenImageIO records the same
 * message; while a PNG is decoded, descriptor 2 points at /dev/null (the
 * message still reaches the caller through the ImageInput's error). Only
 * the thread reading is inside the library then, so nothing else is lost. */
class QuietStderr {
  public:
    explicit QuietStderr(bool on)
    {
        if (!on)
            return;
        std::fflush(stderr);
        int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
        if (null < 0)
            return;
        saved_ = ::fcntl(2, F_DUPFD_CLOEXEC, 3);
        if (saved_ >= 0 && ::dup2(null, 2) < 0) {
            ::close(saved_);
            saved_ = -1;
        }
        ::close(null);
    }
    ~QuietStderr()
    {
        if (saved_ < 0)
            return;
        std::fflush(stderr);
        ::dup2(saved_, 2);
        ::close(saved_);
    }
    QuietStderr(const QuietStderr &) = delete;
    QuietStderr &operator=(const QuietStderr &) = delete;

  private:
    int saved_ = -1;
};


/* OpenImageIO keeps a per-thread error string for failed create(); read it
 * (which clears it) so that a later call does not report a stale one. */
std::string oiio_global_error()
{
    std::string e = OIIO::geterror();
    return e.empty() ? std::string("unknown error") : e;
}

/* OpenImageIO messages sometimes span lines; a wp_error is one line. */
std::string one_line(std::string s)
{
    while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
        s.pop_back();
    std::replace(s.begin(), s.end(), '\n', ' ');
    return s;
}

bool iequal(const char *a, const char *b)
{
    return strcasecmp(a, b) == 0;
}


wp_pixeltype type_from_oiio(TypeDesc t)
{
    switch (t.basetype) {
    case TypeDesc::UINT8:
    case TypeDesc::INT8: return WP_TYPE_UINT8;
    case TypeDesc::UINT16:
    case TypeDesc::INT16: return WP_TYPE_UINT16;
    case TypeDesc::HALF: return WP_TYPE_HALF;
    default: return WP_TYPE_FLOAT; /* float, double, 32-bit integers */
    }
}

/* Checks a header before allocating; file_bytes is 0 when unknown. */
wp_status check_spec(const ImageSpec &spec, const wp_read_options &opt,
                     const char *format, unsigned long long file_bytes,
                     const char *name, wp_error *err)
{
    return wp__io_check_header(spec.width, spec.height, spec.depth, spec.nchannels,
                               max_pixels_per_byte(format, spec),
                               file_bytes, &opt, name, err);
}

wp_status meta_from_spec(wp_image *img, const ImageSpec &spec,
                         const char *name, wp_error *err)
{
    std::string tf = spec.get_string_attribute("textureformat");
    const char *envmap = nullptr;
    if (iequal(tf.c_str(), "LatLong Environment"))
        envmap = "latlong";
    else if (iequal(tf.c_str(), "CubeFace Environment"))
        envmap = "cube";
    wp_status s;
    if (envmap && (s = wp_meta_set(&img->meta, "envmap", envmap, err)) != WP_OK)
        return wp_error_prefix(err, name);
    for (const auto &p : spec.extra_attribs) {
        const std::string &n = p.name().string();
        if (n.compare(0, 10, "worldproj:") != 0)
            continue;
        std::string v = p.get_string();
        if ((s = wp_meta_set(&img->meta, n.c_str(), v.c_str(), err)) != WP_OK)
            return wp_error_prefix(err, name);
    }
    return WP_OK;
}

/* Opens, checks and reads the first subimage of an opened-to-be input. */
wp_status read_input(wp_image **out, ImageInput &in, const std::string &oname,
                     const ImageSpec &config, const wp_read_options &opt,
                     unsigned long long file_bytes,
                     void (*sized)(void *, int, int, int), void *user,
                     const char *name, wp_error *err)
{
    QuietStderr quiet(std::strcmp(in.format_name(), "png") == 0);
    ImageSpec spec;
    if (!in.open(oname, spec, config)) {
        std::string e = one_line(in.geterror());
        return wp_error_set(err, WP_ERR_DATA, "%s: %s", name,
                            e.empty() ? "not an image file OIIO can read"
                                      : e.c_str());
    }
    wp_status s = check_spec(spec, opt, in.format_name(), file_bytes, name, err);
    if (s != WP_OK)
        return s;
    if (sized)
        sized(user, spec.width, spec.height, spec.nchannels);
    wp_image *img = nullptr;
    s = wp_image_create_padded(&img, spec.width, spec.height, spec.nchannels,
                               WP_IMAGE_PAD, err);
    if (s != WP_OK)
        return wp_error_prefix(err, name);
    bool ok;
    try {
        ok = in.read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, img->data,
                           OIIO::AutoStride,
                           (OIIO::stride_t)(img->stride * sizeof(float)));
    } catch (...) {
        wp_image_destroy(img);
        throw;
    }
    std::string e = one_line(in.geterror());
    in.close();
    if (!ok || !e.empty()) {
        wp_image_destroy(img);
        return wp_error_set(err, WP_ERR_DATA, "%s: damaged image data: %s",
                            name, e.empty() ? "read failed" : e.c_str());
    }
    img->type = type_from_oiio(spec.format);
    img->alpha = spec.alpha_channel >= 0 && spec.alpha_channel < spec.nchannels
                     ? spec.alpha_channel
                     : -1;
    for (int c = 0; c < spec.nchannels && c < (int)spec.channelnames.size();
         c++)
        if (!spec.channelnames[c].empty())
            std::snprintf(img->chname[c], WP_CHANNEL_NAME_SIZE, "%s",
                          spec.channelnames[c].c_str());
    wp__colorspace_from_oiio(img->colorspace, sizeof img->colorspace,
                             spec.get_string_attribute("oiio:ColorSpace").c_str(), img->type);
    if ((s = meta_from_spec(img, spec, name, err)) != WP_OK) {
        wp_image_destroy(img);
        return s;
    }
    *out = img;
    return WP_OK;
}

wp_status read_memory(wp_image **out, const unsigned char *data, size_t size,
                      const char *fmt, const wp_read_options &opt,
                      void (*sized)(void *, int, int, int), void *user,
                      const char *name, wp_error *err)
{
    /* OpenImageIO's proxy takes a non-const pointer but only reads. */
    OIIO::Filesystem::IOMemReader proxy(const_cast<unsigned char *>(data), size);
    ImageSpec config;
    void *pp = &proxy;
    config.attribute("oiio:ioproxy", TypeDesc::PTR, &pp);
    auto in = ImageInput::create(fmt, false, &config, &proxy);
    if (!in) {
        std::string e = one_line(oiio_global_error());
        return wp_error_set(err, WP_ERR_DATA, "%s: %s data: %s", name, fmt,
                            e.c_str());
    }
    if (!in->supports("ioproxy"))
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: %s data cannot be read from a pipe", name,
                            fmt);
    wp_status s = read_input(out, *in, std::string("stdin.") + fmt, config, opt,
                             size, sized, user, name, err);
    /* OpenImageIO keeps none of TIFF's XMP packet and of a Radiance
     * header's lines that we read: they are read here (xmp.c). */
    const char *xml;
    size_t xl;
    if (s == WP_OK && ((std::strcmp(in->format_name(), "tiff") == 0 &&
                        wp__tiff_xmp(data, size, &xml, &xl) &&
                        (s = wp__xmp_read(xml, xl, &(*out)->meta, err)) != WP_OK) ||
                       (std::strcmp(in->format_name(), "hdr") == 0 &&
                        (s = wp__hdr_read_tags(data, size, &(*out)->meta, err)) != WP_OK))) {
        wp_error_prefix(err, name);
        wp_image_destroy(*out);
        *out = nullptr;
    }
    return s;
}

/* TIFF's XMP packet (GPano, worldproj's tags: xmp.c), which OpenImageIO's
 * writer makes only of the attributes it knows, set in the file written
 * by name to tname. */
wp_status tiff_xmp(const wp_image *img, const char *tname, const char *name, wp_error *err)
{
    char *xml;
    size_t xl;
    wp_status s = wp__xmp_make(img, true, &xml, &xl, err);
    if (s != WP_OK || !xml)
        return s;
    int fd = ::open(tname, O_RDWR | O_CLOEXEC);
    if (fd < 0)
        s = wp__write_failed(err, name, errno);
    else
        s = wp__tiff_set_xmp(fd, xml, xl, name, err);
    if (fd >= 0 && ::close(fd) != 0 && s == WP_OK)
        s = wp__write_failed(err, name, errno);
    std::free(xml);
    return s;
}

/* ---- writing ---------------------------------------------------------- */


/* The pixel type a format gets for a requested type: the request when it
 * can hold it, else the nearest it can. */
TypeDesc choose_type(const char *format, wp_pixeltype want)
{
    std::string f = format;
    if (f == "openexr")
        return want == WP_TYPE_UINT8 || want == WP_TYPE_HALF ? TypeDesc::HALF
                                                             : TypeDesc::FLOAT;
    if (f == "png")
        return want == WP_TYPE_UINT8 ? TypeDesc::UINT8 : TypeDesc::UINT16;
    if (f == "jpeg")
        return TypeDesc::UINT8;
    if (f == "hdr")
        return TypeDesc::FLOAT;
    if (f == "tiff" && want == WP_TYPE_HALF)
        return TypeDesc::FLOAT; /* OIIO writes half TIFF only on request */
    switch (want) {
    case WP_TYPE_UINT8: return TypeDesc::UINT8;
    case WP_TYPE_UINT16: return TypeDesc::UINT16;
    case WP_TYPE_HALF: return TypeDesc::HALF;
    default: return TypeDesc::FLOAT;
    }
}

/* Clamps n samples into dst: finite and within the output type's range
 * (integer types are clamped to [0, 1] by OpenImageIO's conversion). */
void clamp_finite(float *dst, const float *src, size_t n, TypeDesc type)
{
    wp__clamp_finite(dst, src, n, type.basetype == TypeDesc::HALF ? 65504.0f : FLT_MAX);
}

/* A packed clamped copy of the whole image (for tiled writes). */
std::vector<float> finite_pixels(const wp_image *img, TypeDesc type)
{
    size_t row = (size_t)img->width * (size_t)img->channels;
    std::vector<float> px(row * (size_t)img->height);
    for (int y = 0; y < img->height; y++)
        clamp_finite(px.data() + row * (size_t)y, wp_image_pixel(img, 0, y), row, type);
    return px;
}

/* Writes a scanline image in bands of rows through a small clamped
 * buffer, rather than a clamped copy of the whole image: that copy cost as
 * much as the conversion itself (its page faults above all). Bands of at
 * least 64 rows keep OpenEXR's threaded compression busy. */
bool write_rows(ImageOutput &out, const wp_image *img, TypeDesc type)
{
    size_t row = (size_t)img->width * (size_t)img->channels;
    size_t band = std::max<size_t>(64, ((size_t)8 << 20) / (row * sizeof(float) + 1));
    band = std::min(band, (size_t)img->height);
    std::vector<float> buf(row * band);
    for (int y0 = 0; y0 < img->height; y0 += (int)band) {
        int y1 = std::min(img->height, y0 + (int)band);
        for (int y = y0; y < y1; y++)
            clamp_finite(buf.data() + row * (size_t)(y - y0), wp_image_pixel(img, 0, y),
                         row, type);
        if (!out.write_scanlines(y0, y1, 0, TypeDesc::FLOAT, buf.data()))
            return false;
    }
    return true;
}

ImageSpec output_spec(const wp_image *img, const char *format, TypeDesc type,
                      const wp_write_options &opt, bool pipe)
{
    ImageSpec spec(img->width, img->height, img->channels, type);
    spec.channelnames.clear();
    for (int c = 0; c < img->channels; c++)
        spec.channelnames.emplace_back(img->chname[c]);
    spec.alpha_channel = img->alpha;
    bool exr = std::strcmp(format, "openexr") == 0;
    if (exr)
        spec.attribute("compression",
                       opt.compression ? opt.compression : pipe ? "none" : "piz");
    else if (opt.compression)
        spec.attribute("compression", opt.compression);
    /* zlib's level 6 (libpng's default) cost a fifth of a whole
     * conversion; level 1 is several times faster for files a few per
     * cent larger (3 % on a 4096 × 2048 photograph's cube; the man pages
     * say so). */
    if (std::strcmp(format, "png") == 0)
        spec.attribute("png:compressionLevel", 1);
    /* The EXR and TIFF writers stamp the time unless given a DateTime: an
     * empty one keeps the bytes reproducible (TIFF then has no DateTime
     * tag, EXR an empty capDate). */
    spec.attribute("DateTime", "");
    spec.attribute("oiio:ColorSpace", wp__colorspace_to_oiio(img->colorspace));
    const char *envmap = wp_meta_get(&img->meta, "envmap");
    if (envmap && std::strcmp(envmap, "latlong") == 0)
        spec.attribute("textureformat", "LatLong Environment");
    else if (envmap && std::strcmp(envmap, "cube") == 0)
        spec.attribute("textureformat", "CubeFace Environment");
    for (int i = 0; i < img->meta.count; i++)
        if (std::strncmp(img->meta.attr[i].name, "worldproj:", 10) == 0)
            spec.attribute(img->meta.attr[i].name, img->meta.attr[i].value);
    return spec;
}

/* A seekable proxy over a file descriptor (pread and pwrite at the
 * proxy's position) that remembers the first failed write's errno, which
 * the writers using it may not check. */
class FdProxy : public OIIO::Filesystem::IOProxy {
  public:
    FdProxy(int fd, const std::string &name) : IOProxy(name, Write), fd_(fd) {}
    const char *proxytype() const override { return "worldproj-fd"; }
    size_t write(const void *buf, size_t size) override
    {
        size_t n = pwrite(buf, size, m_pos);
        m_pos += (int64_t)n;
        return n;
    }
    size_t pwrite(const void *buf, size_t size, int64_t offset) override
    {
        const char *p = static_cast<const char *>(buf);
        size_t done = 0;
        while (done < size && !errno_) {
            ssize_t w = ::pwrite(fd_, p + done, size - done, (off_t)offset + (off_t)done);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0)
                errno_ = w < 0 ? errno : EIO;
            else
                done += (size_t)w;
        }
        return done;
    }
    size_t read(void *buf, size_t size) override
    {
        size_t n = pread(buf, size, m_pos);
        m_pos += (int64_t)n;
        return n;
    }
    size_t pread(void *buf, size_t size, int64_t offset) override
    {
        ssize_t r = ::pread(fd_, buf, size, (off_t)offset);
        return r > 0 ? (size_t)r : 0;
    }
    size_t size() const override
    {
        struct stat st;
        return ::fstat(fd_, &st) == 0 ? (size_t)st.st_size : 0;
    }
    int failed() const { return errno_; }

  private:
    int fd_;
    int errno_ = 0;
};

/* Why a file written by name did not read back: the file system's
 * answer where it has one (no space left, beyond the file size limit),
 * else EIO. */
int written_errno(const char *tname)
{
    struct statvfs vfs;
    struct stat st;
    struct rlimit lim;
    if (::statvfs(tname, &vfs) == 0 && vfs.f_bavail == 0)
        return ENOSPC;
    if (::stat(tname, &st) == 0 && ::getrlimit(RLIMIT_FSIZE, &lim) == 0 &&
        lim.rlim_cur != RLIM_INFINITY && (rlim_t)st.st_size >= lim.rlim_cur)
        return EFBIG;
    return EIO;
}

/* Reads a file written by name back whole: it must open as an image of
 * img's size and decode without error (a writer that ignored a failed
 * write leaves a short or hollow file). */
bool reads_back(const char *tname, const wp_image *img)
{
    auto in = ImageInput::open(tname);
    if (!in) {
        OIIO::geterror();
        return false;
    }
    const ImageSpec &spec = in->spec();
    if (spec.width != img->width || spec.height != img->height) {
        in->close();
        return false;
    }
    std::vector<float> px((size_t)spec.width * (size_t)spec.height *
                          (size_t)spec.nchannels);
    bool ok = in->read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, px.data());
    ok = ok && in->geterror().empty();
    in->close();
    return ok;
}

/* Formats whose writers give through FdProxy the bytes (or, for DPX,
 * whose header holds the time, the pixels) they write by name, checked
 * against OpenImageIO 2.4. Not TIFF (broken files through any proxy),
 * not JPEG 2000 (an empty file). */
bool fd_proxy_works(const char *format)
{
    static const char *const ok[] = {"hdr", "bmp", "targa", "pnm", "webp", "gif", "dpx"};
    for (const char *f : ok)
        if (std::strcmp(format, f) == 0)
            return true;
    return false;
}

/* A file written by name that did not read back: the cause the file
 * system gives, else the writer's fault (OpenImageIO 2.4's FITS writer
 * writes RGB files its reader cannot read). */
wp_status not_read_back(const char *tname, const std::string &format, const char *name,
                        wp_error *err)
{
    int e = written_errno(tname);
    if (e != EIO)
        return wp__write_failed(err, name, e);
    return wp_error_set(err, WP_ERR_IO,
                        "%s: the %s file written does not read back whole (the writer "
                        "failed)", name, format.c_str());
}

/* Formats whose writers work through an IOVecOutput proxy in OpenImageIO
 * 2.4 (its TIFF writer, for one, produces broken files that way). */
bool proxy_works(const char *format)
{
    static const char *const ok[] = {"openexr", "png", "jpeg", "hdr"};
    for (const char *f : ok)
        if (std::strcmp(format, f) == 0)
            return true;
    return false;
}

/* The JPEG writer silently keeps only 3 of any number of channels: refuse
 * rather than lose data, except for RGBA, whose alpha JPEG conventionally
 * drops. OpenImageIO 2.4's DPX writer aborts (an assertion) on any count
 * but 1, 3 and 4, its ICO writer on 1, its HEIF writer reads past the
 * rows it is given, its ICO reader (checking an ICO written) frees with
 * the wrong delete: refused before they see them. */
wp_status check_channels(const wp_image *img, const char *format,
                         const char *name, wp_error *err)
{
    int n = img->channels;
    if (std::strcmp(format, "jpeg") == 0 && n != 1 && n != 3 &&
        !(n == 4 && img->alpha == 3))
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: JPEG holds 1 or 3 channels, not %d", name, n);
    if (std::strcmp(format, "dpx") == 0 && n != 1 && n != 3 && n != 4)
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: DPX holds 1, 3 or 4 channels, not %d", name, n);
    if (std::strcmp(format, "webp") == 0 && n != 3 && n != 4) /* its open fails, then its
                                                               * close frees twice */
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: WebP holds 3 or 4 channels, not %d", name, n);
    if (std::strcmp(format, "heif") == 0) /* fuzz_write: tests/fuzz/corpus/write */
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: HEIF is not written here (OpenImageIO 2.4's HEIF writer "
                            "overruns its buffers); write EXR, PNG or TIFF",
                            name);
    if (std::strcmp(format, "ico") == 0 && n == 1)
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: ICO holds 2 to 4 channels, not 1", name);
    if (std::strcmp(format, "ico") == 0) /* fuzz_write: tests/fuzz/corpus/write */
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: ICO is not written here (OpenImageIO 2.4's ICO reader, "
                            "which checks the file written, frees memory wrongly); write "
                            "PNG",
                            name);
    return WP_OK;
}

/* Encodes img with out: into the proxy out was given, or by name. */
wp_status encode(ImageOutput &out, const std::string &oname,
                 const ImageSpec &spec, const wp_image *img, TypeDesc type,
                 const char *name, wp_error *err)
{
    if (!out.open(oname, spec)) {
        std::string e = one_line(out.geterror());
        return wp_error_set(err, WP_ERR_CANTCREATE, "%s: %s", name,
                            e.empty() ? "cannot create image" : e.c_str());
    }
    /* Only a false return counts: OpenImageIO 2.4's TIFF writer with
     * libtiff 4.5 records "failed TIFFWriteCustomDirectory() of the Exif
     * data" for files that are complete and correct. */
    bool ok = write_rows(out, img, type);
    ok = out.close() && ok;
    std::string e = one_line(out.geterror());
    if (!ok)
        return wp_error_set(err, WP_ERR_IO, "%s: %s", name,
                            e.empty() ? "writing the image failed" : e.c_str());
    return WP_OK;
}


/* True when img has tags a Radiance header is given (wp__hdr_add_tags). */
bool has_tags(const wp_image *img)
{
    for (int i = 0; i < img->meta.count; i++)
        if (std::strncmp(img->meta.attr[i].name, "worldproj:", 10) == 0 ||
            std::strcmp(img->meta.attr[i].name, "envmap") == 0)
            return true;
    return false;
}

/* Encodes into a memory proxy and writes the bytes to fd, or (a format
 * whose writer cannot use one) by name to tname. */
wp_status encode_to(const wp_image *img, const char *what, const wp_write_options &opt,
                    bool pipe, int fd, const char *tname, const char *name,
                    wp_error *err)
{
    OIIO::Filesystem::IOVecOutput vec;
    auto out = pipe ? ImageOutput::create(what, &vec) : ImageOutput::create(what);
    if (!out) {
        oiio_global_error();
        if (pipe || opt.format)
            return wp_error_set(err, WP_ERR_CANTCREATE,
                                "%s: OIIO cannot write format '%s'", name, what);
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: OIIO cannot write files of this kind", name);
    }
    bool use_proxy = out->supports("ioproxy") && proxy_works(out->format_name());
    if (pipe && !use_proxy)
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: %s cannot be written to a pipe", name,
                            out->format_name());
    wp_status s = check_channels(img, out->format_name(), name, err);
    if (s != WP_OK)
        return s;
    /* A file: through FdProxy where the writer is known to write through
     * one what it writes by name, else by name and read back. */
    FdProxy fdp(fd, tname ? tname : "");
    /* Radiance HDR: encoded into memory, its header then given the tags. */
    bool hdr = std::strcmp(out->format_name(), "hdr") == 0 && has_tags(img) &&
               out->supports("ioproxy") && (pipe || out->set_ioproxy(&vec));
    bool to_fd = !pipe && !hdr && out->supports("ioproxy") &&
                 fd_proxy_works(out->format_name()) && out->set_ioproxy(&fdp);
    use_proxy = (pipe && use_proxy) || hdr;
    wp_pixeltype want = opt.type ? opt.type : img->type;
    TypeDesc type = choose_type(out->format_name(), want);
    ImageSpec spec = output_spec(img, out->format_name(), type, opt, pipe);
    std::string oname = use_proxy || to_fd ? std::string("out.") + out->format_name() : tname;
    s = encode(*out, oname, spec, img, type, name, err);
    std::string out_format = out->format_name();
    out.reset();
    /* A writer that reports no cause (TIFF's "Could not open" on a full
     * disk): the file system's. */
    bool by_name = !pipe && !to_fd && !hdr;
    if (s != WP_OK && by_name && written_errno(tname) != EIO)
        return wp__write_failed(err, name, written_errno(tname));
    if (to_fd && fdp.failed())
        return wp__write_failed(err, name, fdp.failed());
    if (s == WP_OK && by_name && out_format == "tiff")
        s = tiff_xmp(img, tname, name, err);
    if (s == WP_OK && by_name && !reads_back(tname, img))
        return not_read_back(tname, out_format, name, err);
    if (s != WP_OK || !use_proxy)
        return s;
    const std::vector<unsigned char> &bytes = vec.buffer();
    if (!hdr)
        return wp__write_bytes(fd, bytes.data(), bytes.size(), name, err);
    unsigned char *tagged;
    size_t n;
    if ((s = wp__hdr_add_tags(&img->meta, bytes.data(), bytes.size(), &tagged, &n, err)) != WP_OK)
        return wp_error_prefix(err, name);
    s = wp__write_bytes(fd, tagged, n, name, err);
    std::free(tagged);
    return s;
}

/* Each level is opened as a MIP level of the first (AppendMIPLevel) in
 * 64 × 64 tiles; a cube ("envmap" = "cube") gets the N × N display window
 * that OpenImageIO's texture system expects of an N × 6N strip. */
wp_status mipmap_to(wp_image *const all[], size_t n, const char *what, const char *tname,
                    const wp_write_options &opt, const char *name, wp_error *err)
{
    auto out = ImageOutput::create(what);
    if (!out) {
        oiio_global_error();
        return wp_error_set(err, WP_ERR_CANTCREATE, "%s: OIIO cannot write files of this kind", name);
    }
    /* TIFF (.tif, .tx as maketx writes it) keeps its levels as subimages
     * that the reader takes for MIP levels once "textureformat" is set. */
    bool as_subimages = !out->supports("mipmap") && out->supports("multiimage") &&
                        out->supports("appendsubimage");
    if ((!out->supports("mipmap") && !as_subimages) || !out->supports("tiles"))
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: %s files cannot hold tiled mip-maps (use .exr, .tx or .tif)",
                            name, out->format_name());
    wp_pixeltype want = opt.type ? opt.type : all[0]->type;
    TypeDesc type = choose_type(out->format_name(), want);
    bool cube = false;
    if (const char *e = wp_meta_get(&all[0]->meta, "envmap"))
        cube = std::strcmp(e, "cube") == 0;
    wp_status s = WP_OK;
    for (size_t i = 0; i < n && s == WP_OK; i++) {
        ImageSpec spec = output_spec(all[0], out->format_name(), type, opt, false);
        spec.width = spec.full_width = all[i]->width;
        spec.height = spec.full_height = all[i]->height;
        if (cube)
            spec.full_height = spec.full_width;
        spec.tile_width = spec.tile_height = 64;
        spec.tile_depth = 1;
        if (as_subimages)
            spec.attribute("textureformat", cube ? "CubeFace Environment" : "Plain Texture");
        ImageOutput::OpenMode next =
            as_subimages ? ImageOutput::AppendSubimage : ImageOutput::AppendMIPLevel;
        bool ok = out->open(tname, spec, i ? next : ImageOutput::Create);
        ok = ok && out->write_image(TypeDesc::FLOAT, finite_pixels(all[i], type).data());
        if (!ok) {
            std::string e = one_line(out->geterror());
            s = wp_error_set(err, WP_ERR_IO, "%s: %s", name,
                             e.empty() ? "writing the mip-map failed" : e.c_str());
        }
    }
    if (!out->close() && s == WP_OK)
        s = wp_error_set(err, WP_ERR_IO, "%s: %s", name, one_line(out->geterror()).c_str());
    if (s == WP_OK && !reads_back(tname, all[0]))
        s = not_read_back(tname, out->format_name(), name, err);
    return s;
}

/* ---- the module's table ----------------------------------------------- */

/* OpenImageIO's thread pool (its writers use it) is otherwise torn down
 * by static destructors at exit, its threads ending while
 * LeakSanitizer's end-of-run check stops the world (whose tracer then
 * crashes, a quarter of the runs): join them in an exit handler, which
 * runs before that check. */
void join_pool()
{
    OIIO::default_thread_pool()->resize(0);
}

/* The writers' pool, made by the first write (never at loading: reads
 * decode in a forked child, io_child.c, where a pool made by the parent
 * has no threads and OpenImageIO would wait on them for ever). The pool is
 * made first, so that its destructor is registered before (and runs
 * after) the handler. */
void writer_pool()
{
    static const bool registered = OIIO::default_thread_pool() && std::atexit(join_pool) == 0;
    (void)registered;
}


wp_status api_read(wp_image **out, const unsigned char *data, size_t size,
                   const char *format, const wp_read_options *opt,
                   void (*sized)(void *, int, int, int), void *user, const char *name,
                   wp_error *err)
{
    *out = nullptr;
    /* In the child: this thread alone (a pool the parent made has no
     * threads here). */
    OIIO::attribute("threads", 1);
    return wp__guarded(name, err, [&]() -> wp_status {
        return read_memory(out, data, size, format, *opt, sized, user, name, err);
    });
}

wp_status api_encode(const wp_image *img, const char *what, const wp_write_options *opt,
                     bool pipe, int fd, const char *tname, const char *name,
                     wp_error *err)
{
    writer_pool();
    return wp__guarded(name, err, [&]() -> wp_status {
        return encode_to(img, what, *opt, pipe, fd, tname, name, err);
    });
}

wp_status api_mipmap(wp_image *const levels[], size_t n, const char *what,
                     const char *tname, const wp_write_options *opt, const char *name,
                     wp_error *err)
{
    writer_pool();
    return wp__guarded(name, err, [&]() -> wp_status {
        return mipmap_to(levels, n, what, tname, *opt, name, err);
    });
}

wp_pixeltype api_output_type(const char *what, wp_pixeltype requested)
{
    try {
        auto out = ImageOutput::create(what);
        if (!out) {
            OIIO::geterror();
            return WP_TYPE_UNKNOWN;
        }
        return type_from_oiio(choose_type(out->format_name(), requested));
    } catch (...) {
        return WP_TYPE_UNKNOWN;
    }
}

bool api_holds_alpha(const char *what)
{
    try {
        auto out = ImageOutput::create(what);
        if (!out) {
            OIIO::geterror();
            return true;
        }
        return out->supports("alpha");
    } catch (...) {
        return true;
    }
}

const wp__oiio_api table = {WP__OIIO_ABI, api_read, api_encode, api_mipmap,
                            api_output_type, api_holds_alpha};


} // namespace

extern "C" __attribute__((visibility("default"))) const wp__oiio_api *wp__oiio_module(void)
{
    return &table;
}
