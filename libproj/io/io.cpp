/* io.cpp — reading and writing images: the front that every format goes
 * through, and the dispatch to the codecs.
 *
 * Reading takes the whole input into memory with read(2): a file by its
 * one descriptor (a FIFO or a process substitution is opened once and read
 * as a stream, never reopened), standard input the same way; a file that
 * is not a regular one, and standard input, are bounded by
 * max_stdin_bytes. Nothing is mapped, so a file truncated under us is a
 * short read, not SIGBUS. The format is found from the first bytes, from
 * an allow-list of the formats environment maps come in (formats[]),
 * never from a file name; anything else is refused as soon as its first
 * bytes are in (/dev/zero costs 64 KiB). An OpenEXR header's attribute
 * sizes are checked against the file's size before any codec sees it.
 * EXR, PNG and JPEG are decoded here; the rest by the OpenImageIO module
 * (io_oiio.cpp, loaded on first use: io_module.c) in a limited child
 * process (io_child.c), which checks the header and reads every pixel as
 * float. An allocation failure inside a decoder, after the header checks
 * have bounded the image, is the file's doing: bad data.
 *
 * Writing encodes into memory or a unique temporary file beside the
 * target; the temporary file is fsync'ed and renamed over the target, so
 * that a failure never leaves a partial file and never touches an existing
 * one. Standard output gets the bytes only once encoding has succeeded.
 *
 * Every exception stops at the C functions at the bottom.
 */
#include "io/io_private.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <fcntl.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

namespace {

const unsigned long long default_max_pixels = 1ull << 31;
const size_t default_max_stdin = (size_t)4 << 30;

const int default_max_side = 1 << 20;

bool is_stdio(const char *path)
{
    return std::strcmp(path, "-") == 0;
}

/* ---- reading ---------------------------------------------------------- */

/* The whole buffer's bytes, freed with it. */
struct Bytes : wp__bytes {
    Bytes() : wp__bytes{nullptr, 0, 0} {}
    ~Bytes() { std::free(data); }
    Bytes(const Bytes &) = delete;
    Bytes &operator=(const Bytes &) = delete;
};

/* The allow-list: the formats environment maps come in, each by its
 * magic number (at `at` in the file), with the OpenImageIO format name
 * that reads it. Formats without a magic number (TGA) and the rest of
 * OpenImageIO's plugins (ICO, DDS, zfile, its "null" pseudo-format, ...)
 * are not read at all. The man pages' INPUT FORMATS say the same. */
struct Magic {
    const char *bytes;
    size_t len, at;
    const char *format;
};
const Magic formats[] = {
    {"\x76\x2f\x31\x01", 4, 0, "openexr"},
    {"\x89PNG\r\n\x1a\n", 8, 0, "png"},
    {"\xff\xd8\xff", 3, 0, "jpeg"},
    {"#?RADIANCE", 10, 0, "hdr"},
    {"#?RGBE", 6, 0, "hdr"},
    {"II*\0", 4, 0, "tiff"},
    {"MM\0*", 4, 0, "tiff"},
    {"PF", 2, 0, "pnm"}, /* PFM, colour and grey */
    {"Pf", 2, 0, "pnm"},
    {"P5", 2, 0, "pnm"}, /* binary PGM and PPM */
    {"P6", 2, 0, "pnm"},
    {"BM", 2, 0, "bmp"},
    {"\0\0\0\x0cjP  \r\n\x87\n", 12, 0, "jpeg2000"}, /* JP2, and a bare codestream */
    {"\xff\x4f\xff\x51", 4, 0, "jpeg2000"},
    {"SDPX", 4, 0, "dpx"}, /* big- and little-endian */
    {"XPDS", 4, 0, "dpx"},
    {"WEBP", 4, 8, "webp"}, /* after "RIFF" and a size, checked below */
};
const char allowed_names[] =
    "EXR, PNG, JPEG, Radiance HDR, TIFF, PFM, PPM/PGM, BMP, WebP, JPEG 2000, DPX";
/* Enough bytes for every magic number (a shorter input is sniffed whole). */
const size_t sniff_bytes = 64;

/* The OpenImageIO format name for a buffer's magic number, or NULL. */
const char *sniff_format(const unsigned char *b, size_t n)
{
    for (const Magic &m : formats)
        if (n >= m.at + m.len && std::memcmp(b + m.at, m.bytes, m.len) == 0 &&
            (m.at == 0 || std::memcmp(b, "RIFF", 4) == 0))
            return m.format;
    return nullptr;
}

wp_status not_allowed(const char *name, wp_error *err)
{
    return wp_error_set(err, WP_ERR_DATA,
                        "%s: not an image file of a format read here (%s)", name,
                        allowed_names);
}

/* Reads fd to its end, at most max bytes, refusing as soon as the first
 * bytes are in when they are no format of the allow-list. */
wp_status read_fd_whole(int fd, size_t max, Bytes &buf, const char *name, wp_error *err)
{
    bool sniffed = false;
    /* Grow geometrically and read into the free space: a pipe gives at
     * most 64 KiB a read. */
    size_t populated = 0; /* bytes of buf.data known faulted in */
    for (;;) {
        if (buf.size > max)
            return wp_error_set(err, WP_ERR_DATA,
                                "%s: input is larger than %zu bytes", name,
                                max);
        if (buf.cap - buf.size < ((size_t)1 << 16) &&
            wp__bytes_reserve(&buf, buf.size + ((size_t)1 << 16)) != 0)
            return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
        /* The next reads' pages, 4 MiB ahead of them in one call. */
        if (populated < buf.size || populated > buf.cap)
            populated = buf.size;
        if (populated - buf.size < ((size_t)2 << 20)) {
            size_t ahead = std::min(buf.cap - populated, (size_t)4 << 20);
            wp__populate(buf.data + populated, ahead);
            populated += ahead;
        }
        ssize_t n = ::read(fd, buf.data + buf.size, buf.cap - buf.size);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            return wp_error_set(err, WP_ERR_IO, "%s: %s", name,
                                std::strerror(errno));
        }
        if (n == 0)
            break;
        buf.size += (size_t)n;
        if (!sniffed && buf.size >= sniff_bytes) {
            if (!sniff_format(buf.data, buf.size))
                return not_allowed(name, err);
            sniffed = true;
        }
    }
    if (buf.size > max)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: input is larger than %zu bytes", name, max);
    return WP_OK;
}

/* OpenEXR allocates each header attribute of a type it does not know at
 * the size the header claims before reading it, and a preview image at its
 * claimed width × height (a 1 KB file can ask for gigabytes): walk the
 * attributes in the first bytes of the file (b[0..n)) as OpenEXR reads
 * them (a channel list by its content, whatever its size says) and refuse
 * a size that runs past the file's end (file_bytes). What cannot be seen
 * in b is left to OpenEXR. Returns the offending size, or 0. */
long long exr_bad_attribute(const unsigned char *b, size_t n,
                            unsigned long long file_bytes)
{
    if (n < 8 || std::memcmp(b, "\x76\x2f\x31\x01", 4) != 0)
        return 0;
    bool multipart = (b[5] & 0x10) != 0;
    size_t p = 8;
    auto cstring = [&](size_t &q) {
        const void *z = q < n ? std::memchr(b + q, 0, n - q) : nullptr;
        if (!z)
            return false;
        q = (size_t)(static_cast<const unsigned char *>(z) - b) + 1;
        return true;
    };
    while (p < n) {
        if (b[p] == 0) { /* the end of a header */
            if (!multipart || ++p >= n || b[p] == 0)
                return 0;
            continue;
        }
        size_t type = p;
        if (!cstring(p) || (type = p, !cstring(p)) || p + 4 > n)
            return 0;
        long long size = (long long)((uint32_t)b[p] | (uint32_t)b[p + 1] << 8 |
                                     (uint32_t)b[p + 2] << 16 |
                                     (uint32_t)b[p + 3] << 24);
        if (size >= 1ll << 31)
            size -= 1ll << 32; /* a signed int in the file */
        p += 4;
        if (size < 0 || (unsigned long long)size > file_bytes - p)
            return size;
        const char *t = reinterpret_cast<const char *>(b + type);
        if (std::strcmp(t, "chlist") == 0) {
            while (p < n && b[p] != 0)
                if (!cstring(p) || (p += 16) > n)
                    return 0;
            p++;
            continue;
        }
        if (std::strcmp(t, "preview") == 0 && p + 8 <= n) {
            unsigned long long w = (uint32_t)b[p] | (uint32_t)b[p + 1] << 8 |
                                   (uint32_t)b[p + 2] << 16 | (uint32_t)b[p + 3] << 24;
            unsigned long long h = (uint32_t)b[p + 4] | (uint32_t)b[p + 5] << 8 |
                                   (uint32_t)b[p + 6] << 16 | (uint32_t)b[p + 7] << 24;
            if (w * h * 4 > file_bytes - p)
                return (long long)(w * h * 4);
        }
        p += (size_t)size;
    }
    return 0;
}

wp_status check_exr_header(const unsigned char *b, size_t n,
                           unsigned long long file_bytes, const char *name,
                           wp_error *err)
{
    long long bad = exr_bad_attribute(b, n, file_bytes);
    if (bad)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: damaged OpenEXR header: an attribute of %lld "
                            "bytes in a file of %llu",
                            name, bad, file_bytes);
    return WP_OK;
}

/* ---- the built-in codecs ----------------------------------------------- */

wp_status png_write(const wp_image *img, const wp_write_options *opt, bool, int fd,
                    const char *name, wp_error *err)
{
    return wp__png_write(img, opt, fd, opt->threads, name, err);
}

wp_pixeltype jpeg_type(wp_pixeltype) { return WP_TYPE_UINT8; }

/* A format read and written here rather than by the OpenImageIO module:
 * its sniffed name, the format names and file extensions that select its
 * writer (NULL-terminated), and its functions. */
struct Codec {
    const char *sniffed;
    const char *const *formats, *const *exts;
    wp_status (*read)(wp_image **, const unsigned char *, size_t, const wp_read_options *,
                      const char *, wp_error *);
    wp_status (*write)(const wp_image *, const wp_write_options *, bool pipe, int fd,
                       const char *, wp_error *);
    wp_pixeltype (*type)(wp_pixeltype);
};

/* "openexr" is a format name, not an extension; the JPEG names are those
 * OpenImageIO gives its writer. */
const char *const exr_formats[] = {"exr", "openexr", nullptr}, *const exr_exts[] = {"exr", nullptr};
const char *const png_names[] = {"png", nullptr};
const char *const jpeg_names[] = {"jpeg", "jpg", "jpe", "jif", "jfif", "jfi", nullptr};

const Codec codecs[] = {
    {"openexr", exr_formats, exr_exts, wp__exr_read, wp__exr_write, wp__exr_type},
    {"png", png_names, png_names, wp__png_read, png_write, wp__png_type},
    {"jpeg", jpeg_names, jpeg_names, wp__jpeg_read, wp__jpeg_write, jpeg_type},
};

/* The codec for a sniffed format name, or NULL. */
const Codec *sniffed_codec(const char *fmt)
{
    for (const Codec &c : codecs)
        if (fmt && std::strcmp(fmt, c.sniffed) == 0)
            return &c;
    return nullptr;
}

/* True when format (if not NULL), else path's extension, is one of names
 * (NULL-terminated). */
bool names_format(const char *format, const char *path, const char *const names[])
{
    const char *what = format;
    if (!what) {
        const char *slash = std::strrchr(path, '/');
        const char *dot = std::strrchr(slash ? slash + 1 : path, '.');
        if (!dot)
            return false;
        what = dot + 1;
    }
    for (; *names; names++)
        if (strcasecmp(what, *names) == 0)
            return true;
    return false;
}

/* The codec that writes format (if not NULL), else path's extension, or
 * NULL for the module. */
const Codec *writer_codec(const char *format, const char *path)
{
    for (const Codec &c : codecs)
        if (names_format(format, path, format ? c.formats : c.exts))
            return &c;
    return nullptr;
}

bool is_exr(const char *format, const char *path)
{
    return writer_codec(format, path) == &codecs[0];
}

wp_status read_memory(wp_image **out, const unsigned char *data, size_t size,
                      const wp_read_options &opt, const char *name,
                      wp_error *err)
{
    if (size == 0)
        return wp_error_set(err, WP_ERR_DATA, "%s: no input", name);
    const char *fmt = sniff_format(data, size);
    if (!fmt)
        return not_allowed(name, err);
    wp_status s = check_exr_header(data, size, size, name, err);
    if (s != WP_OK)
        return s;
    if (const Codec *c = sniffed_codec(fmt)) {
        try {
            return c->read(out, data, size, &opt, name, err);
        } catch (const std::bad_alloc &) {
            return wp_error_set(err, WP_ERR_DATA,
                                "%s: damaged file: decoding it needs more memory than an "
                                "image of its size",
                                name);
        }
    }
    const wp__oiio_api *oiio = wp__oiio(name, err);
    if (!oiio)
        return WP_ERR_CONFIG;
    return wp__oiio_read_child(out, oiio, data, size, fmt, &opt, name, err);
}

wp_status read_stdin(wp_image **out, const wp_read_options &opt,
                     wp_error *err)
{
    const char *name = "<stdin>";
    Bytes buf;
    wp_status s = read_fd_whole(0, opt.max_stdin_bytes, buf, name, err);
    if (s != WP_OK)
        return s;
    return read_memory(out, buf.data, buf.size, opt, name, err);
}

wp_status read_file(wp_image **out, const char *path,
                    const wp_read_options &opt, wp_error *err)
{
    /* One open, then fstat: a FIFO must not be opened twice (its writer
     * is gone after the first), and what is read is what was checked. */
    int fd = ::open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return wp_error_set(err, WP_ERR_NOINPUT, "%s: %s", path,
                            std::strerror(errno));
    struct stat st;
    if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
        int e = S_ISDIR(st.st_mode) ? EISDIR : errno;
        ::close(fd);
        return wp_error_set(err, WP_ERR_NOINPUT, "%s: %s", path, std::strerror(e));
    }
    Bytes buf;
    size_t max = opt.max_stdin_bytes;
    if (S_ISREG(st.st_mode)) {
        /* A regular file is read whole, in one allocation of its size. */
        max = (size_t)-1;
        if (st.st_size > 0 && wp__bytes_reserve(&buf, (size_t)st.st_size + ((size_t)1 << 16) + 1) != 0) {
            ::close(fd);
            return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", path);
        }
    }
    wp_status s = read_fd_whole(fd, max, buf, path, err);
    ::close(fd);
    if (s != WP_OK)
        return s;
    return read_memory(out, buf.data, buf.size, opt, path, err);
}

/* ---- writing ---------------------------------------------------------- */

wp_status write_stdout(const wp_image *img, const wp_write_options &opt,
                       wp_error *err)
{
    const char *name = "<stdout>";
    if (!opt.allow_terminal && ::isatty(1))
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: refusing to write binary image data to a "
                            "terminal",
                            name);
    const char *fmt = opt.format ? opt.format : "openexr";
    std::fflush(stdout);
    if (const Codec *c = writer_codec(fmt, nullptr))
        return c->write(img, &opt, true, 1, name, err);
    const wp__oiio_api *oiio = wp__oiio(name, err);
    if (!oiio)
        return WP_ERR_CONFIG;
    return oiio->encode(img, fmt, &opt, true, 1, nullptr, name, err);
}

/* A unique temporary file beside a target (named like it, with its
 * extension, so that a writer choosing its format by name sees the same
 * one), which commit() gives the target's mode, fsyncs and renames over
 * the target; until then the destructor removes it. The caller's
 * temp_file hook knows its name while it exists, so that a tool's signal
 * handler can remove it too. */
class TempFile {
  public:
    explicit TempFile(const wp_write_options &opt) : opt_(opt) {}
    ~TempFile()
    {
        if (fd_ >= 0)
            ::close(fd_);
        if (!name_.empty()) {
            ::unlink(name_.c_str());
            if (opt_.temp_file)
                opt_.temp_file(opt_.temp_user, nullptr);
        }
    }
    TempFile(const TempFile &) = delete;
    TempFile &operator=(const TempFile &) = delete;

    /* Checks what path names and creates the file (WP_ERR_CANTCREATE). */
    wp_status create(const char *path, wp_error *err)
    {
        path_ = path;
        exists_ = ::stat(path, &st_) == 0;
        if (exists_ && S_ISDIR(st_.st_mode))
            return wp_error_set(err, WP_ERR_CANTCREATE, "%s: %s", path,
                                std::strerror(EISDIR));
        if (exists_ && !S_ISREG(st_.st_mode))
            return wp_error_set(err, WP_ERR_CANTCREATE,
                                "%s: not a regular file", path);
        size_t slash = path_.rfind('/');
        dir_ = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
        std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
        if (base.empty())
            return wp_error_set(err, WP_ERR_CANTCREATE, "%s: %s", path,
                                std::strerror(EISDIR));
        size_t dot = base.rfind('.');
        std::string ext = dot == std::string::npos || dot == 0 ? "" : base.substr(dot);
        std::string tmpl = dir_ + "." + base + ".XXXXXX" + ext;
        std::vector<char> tmp(tmpl.begin(), tmpl.end());
        tmp.push_back('\0');
        fd_ = ::mkstemps(tmp.data(), (int)ext.size());
        if (fd_ < 0)
            return wp_error_set(err, WP_ERR_CANTCREATE, "%s: %s", path,
                                std::strerror(errno));
        name_ = tmp.data();
        if (opt_.temp_file)
            opt_.temp_file(opt_.temp_user, name_.c_str());
        return WP_OK;
    }
    int fd() const { return fd_; }
    const char *name() const { return name_.c_str(); }

    wp_status commit(wp_error *err)
    {
        const char *path = path_.c_str();
        mode_t mode = exists_ ? (st_.st_mode & 07777) : (mode_t)wp__new_file_mode();
        if (::fchmod(fd_, mode) != 0 || ::fsync(fd_) != 0)
            return wp_error_set(err, WP_ERR_IO, "%s: %s", path, std::strerror(errno));
        int rc = ::close(fd_);
        fd_ = -1;
        if (rc != 0 || ::rename(name_.c_str(), path) != 0)
            return wp_error_set(err, WP_ERR_IO, "%s: %s", path, std::strerror(errno));
        name_.clear();
        if (opt_.temp_file)
            opt_.temp_file(opt_.temp_user, nullptr);
        /* Make the rename durable too; a failure here loses nothing written. */
        int dfd = ::open(dir_.empty() ? "." : dir_.c_str(),
                         O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (dfd >= 0) {
            (void)::fsync(dfd);
            ::close(dfd);
        }
        return WP_OK;
    }

  private:
    const wp_write_options &opt_;
    std::string path_, dir_, name_;
    struct stat st_;
    bool exists_ = false;
    int fd_ = -1;
};

wp_status write_file(const wp_image *img, const char *path,
                     const wp_write_options &opt, wp_error *err)
{
    TempFile tmp(opt);
    wp_status s = tmp.create(path, err);
    if (s != WP_OK)
        return s;
    if (const Codec *c = writer_codec(opt.format, path)) {
        s = c->write(img, &opt, false, tmp.fd(), path, err);
        return s != WP_OK ? s : tmp.commit(err);
    }
    const wp__oiio_api *oiio = wp__oiio(path, err);
    if (!oiio)
        return WP_ERR_CONFIG;
    s = oiio->encode(img, opt.format ? opt.format : path, &opt, false, tmp.fd(),
                     tmp.name(), path, err);
    return s != WP_OK ? s : tmp.commit(err);
}

wp_status check_image(const wp_image *img, wp_error *err)
{
    if (!img || !img->data || img->width <= 0 || img->height <= 0 ||
        img->channels <= 0 || img->channels > WP_MAX_CHANNELS ||
        img->stride < (size_t)img->width * (size_t)img->channels)
        return wp_error_set(err, WP_ERR_USAGE, "invalid image to write");
    return WP_OK;
}

/* The caller's options, zeros replaced by the defaults. */
wp_read_options read_options(const wp_read_options *opt)
{
    wp_read_options o;
    wp_read_options_init(&o);
    if (opt) {
        if (opt->max_pixels)
            o.max_pixels = opt->max_pixels;
        if (opt->max_stdin_bytes)
            o.max_stdin_bytes = opt->max_stdin_bytes;
        if (opt->max_side > 0)
            o.max_side = opt->max_side;
        if (opt->max_channels > 0 && opt->max_channels < WP_MAX_CHANNELS)
            o.max_channels = opt->max_channels;
        o.decode_table = opt->decode_table;
        o.decode_user = opt->decode_user;
    }
    return o;
}

} // namespace

extern "C" {

void wp_read_options_init(wp_read_options *opt)
{
    opt->max_pixels = default_max_pixels;
    opt->max_stdin_bytes = default_max_stdin;
    opt->max_side = default_max_side;
    opt->max_channels = WP_MAX_CHANNELS;
    opt->decode_table = nullptr;
    opt->decode_user = nullptr;
}

void wp_write_options_init(wp_write_options *opt)
{
    opt->type = WP_TYPE_UNKNOWN;
    opt->threads = 0;
    opt->format = nullptr;
    opt->compression = nullptr;
    opt->allow_terminal = false;
    opt->temp_file = nullptr;
    opt->temp_user = nullptr;
}

wp_status wp_image_read(wp_image **out, const char *path,
                        const wp_read_options *opt, wp_error *err)
{
    *out = nullptr;
    const char *name = is_stdio(path) ? "<stdin>" : path;
    return wp__guarded(name, err, [&]() -> wp_status {
        wp_read_options o = read_options(opt);
        return is_stdio(path) ? read_stdin(out, o, err)
                              : read_file(out, path, o, err);
    });
}

wp_status wp_image_read_memory(wp_image **out, const void *data, size_t size,
                               const char *name, const wp_read_options *opt,
                               wp_error *err)
{
    *out = nullptr;
    if (!name)
        name = "<memory>";
    return wp__guarded(name, err, [&]() -> wp_status {
        return read_memory(out, static_cast<const unsigned char *>(data), size,
                           read_options(opt), name, err);
    });
}

wp_status wp_image_write(const wp_image *img, const char *path,
                         const wp_write_options *opt, wp_error *err)
{
    const char *name = is_stdio(path) ? "<stdout>" : path;
    return wp__guarded(name, err, [&]() -> wp_status {
        wp_write_options o;
        wp_write_options_init(&o);
        if (opt)
            o = *opt;
        wp_status s = check_image(img, err);
        if (s != WP_OK)
            return wp_error_prefix(err, name);
        return is_stdio(path) ? write_stdout(img, o, err)
                              : write_file(img, path, o, err);
    });
}

wp_pixeltype wp_io_output_type(const char *path, const char *format,
                               wp_pixeltype requested)
{
    /* "-" without a format is EXR: writer_codec must see it as a format, not
     * as a file name (that loaded the module for every pipe). */
    const char *fmt = format ? format : (is_stdio(path) ? "openexr" : nullptr);
    const char *what = fmt ? fmt : path;
    if (const Codec *c = writer_codec(fmt, path))
        return c->type(requested);
    wp_pixeltype t = WP_TYPE_UNKNOWN;
    if (const wp__oiio_api *oiio = wp__oiio(what, nullptr))
        t = oiio->output_type(what, requested);
    return t ? t : requested ? requested : WP_TYPE_FLOAT;
}

bool wp_io_can_write(const char *path)
{
    if (writer_codec(nullptr, path))
        return true;
    const wp__oiio_api *oiio = wp__oiio(path, nullptr);
    return oiio && oiio->output_type(path, WP_TYPE_FLOAT) != WP_TYPE_UNKNOWN;
}

} // extern "C"

/* The tiled, mip-mapped writer. OpenEXR's mip-mapped files hold every
 * level down to 1 × 1 (sizes rounded down); levels past those the caller
 * gives are 2 × 2 box reductions of the last one. */
namespace {

wp_status reduce_level(const wp_image *a, wp_image **out, wp_error *err)
{
    int w = std::max(1, a->width / 2), h = std::max(1, a->height / 2);
    wp_status s = wp_image_create_like(out, a, w, h, err);
    if (s != WP_OK)
        return s;
    const int C = a->channels;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int x0 = std::min(2 * x, a->width - 1), x1 = std::min(2 * x + 1, a->width - 1);
            int y0 = std::min(2 * y, a->height - 1), y1 = std::min(2 * y + 1, a->height - 1);
            float *o = wp_image_pixel(*out, x, y);
            for (int c = 0; c < C; c++)
                o[c] = 0.25f * (wp_image_pixel(a, x0, y0)[c] + wp_image_pixel(a, x1, y0)[c] +
                                wp_image_pixel(a, x0, y1)[c] + wp_image_pixel(a, x1, y1)[c]);
        }
    return WP_OK;
}
wp_status write_mipmap(wp_image *const levels[], int n, const char *path,
                       const wp_write_options &opt, wp_error *err)
{
    std::vector<wp_image *> all(levels, levels + n), owned;
    struct Owned {
        std::vector<wp_image *> &v;
        ~Owned()
        {
            for (wp_image *o : v)
                wp_image_destroy(o);
        }
    } cleanup{owned};
    while (all.back()->width > 1 || all.back()->height > 1) {
        wp_image *r = nullptr;
        wp_status s = reduce_level(all.back(), &r, err);
        if (s != WP_OK)
            return s;
        owned.push_back(r);
        all.push_back(r);
    }
    TempFile tmp(opt);
    wp_status s = tmp.create(path, err);
    if (s != WP_OK)
        return s;
    if (is_exr(opt.format, path)) {
        s = wp__exr_write_mipmap(all.data(), all.size(), &opt, tmp.fd(), path, err);
        return s != WP_OK ? s : tmp.commit(err);
    }
    const wp__oiio_api *oiio = wp__oiio(path, err);
    if (!oiio)
        return WP_ERR_CONFIG;
    s = oiio->write_mipmap(all.data(), all.size(), opt.format ? opt.format : path,
                           tmp.name(), &opt, path, err);
    return s != WP_OK ? s : tmp.commit(err);
}

} // namespace

extern "C" wp_status wp_image_write_mipmap(wp_image *const levels[], int n,
                                           const char *path,
                                           const wp_write_options *opt,
                                           wp_error *err)
{
    const char *name = is_stdio(path) ? "<stdout>" : path;
    return wp__guarded(name, err, [&]() -> wp_status {
        wp_write_options o;
        wp_write_options_init(&o);
        if (opt)
            o = *opt;
        if (n < 1)
            return wp_error_set(err, WP_ERR_USAGE, "%s: no levels to write", name);
        for (int i = 0; i < n; i++)
            if (check_image(levels[i], err) != WP_OK)
                return wp_error_prefix(err, name);
        if (is_stdio(path))
            return wp_error_set(err, WP_ERR_CANTCREATE,
                                "%s: a tiled mip-mapped file cannot be written to a pipe "
                                "(use --levels-template or a file name)", name);
        return write_mipmap(levels, n, path, o, err);
    });
}
