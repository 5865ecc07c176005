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
 * EXR, PNG, JPEG and most TIFF are decoded here; the rest by the OpenImageIO module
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
    {"PF", 2, 0, "pfm"}, /* PFM, colour and grey: io_pnm.c */
    {"Pf", 2, 0, "pfm"},
    {"P5", 2, 0, "ppm"}, /* binary PGM and PPM: io_pnm.c */
    {"P6", 2, 0, "ppm"},
    {"BM", 2, 0, "bmp"},
    {"\0\0\0\x0cjP  \r\n\x87\n", 12, 0, "jpeg2000"}, /* JP2, and a bare codestream */
    {"\xff\x4f\xff\x51", 4, 0, "jpeg2000"},
    {"SDPX", 4, 0, "dpx"}, /* big- and little-endian */
    {"XPDS", 4, 0, "dpx"},
    {"WEBP", 4, 8, "webp"}, /* after "RIFF" and a size, checked below */
    {"\xabKTX 20\xbb\r\n\x1a\n", 12, 0, "ktx"}, /* KTX2 and KTX 1.1: io_ktx.c */
    {"\xabKTX 11\xbb\r\n\x1a\n", 12, 0, "ktx"},
    /* DDS by io_dds.c alone, which reads the float and RGB9E5 textures and
     * refuses the rest: OpenImageIO's DDS reader is not trusted (a small
     * file looped it for ever). */
    {"DDS ", 4, 0, "wp-dds"},
};
const char allowed_names[] =
    "EXR, PNG, JPEG, Radiance HDR, TIFF, PFM, PPM/PGM, BMP, WebP, JPEG 2000, DPX, KTX, "
    "KTX2, float DDS";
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

wp_pixeltype gpu_type(wp_pixeltype t) { return t == WP_TYPE_FLOAT ? t : WP_TYPE_HALF; }

/* A GPU texture writer (io_ktx.c, io_dds.c): the levels given, all of them. */
typedef wp_status (*levels_writer)(const wp_image *const[], size_t, const wp_write_options *,
                                   int, const char *, wp_error *);

template <levels_writer W>
wp_status one_level(const wp_image *img, const wp_write_options *opt, bool, int fd,
                    const char *name, wp_error *err)
{
    return W(&img, 1, opt, fd, name, err);
}

wp_status pfm_write(const wp_image *img, const wp_write_options *opt, bool, int fd,
                    const char *name, wp_error *err)
{
    return wp__pnm_write(img, opt, true, fd, name, err);
}

wp_status ppm_write(const wp_image *img, const wp_write_options *opt, bool, int fd,
                    const char *name, wp_error *err)
{
    return wp__pnm_write(img, opt, false, fd, name, err);
}

wp_pixeltype pfm_type(wp_pixeltype) { return WP_TYPE_FLOAT; }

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
    levels_writer write_levels; /* for mip-maps: all levels given, no more */
};

/* "openexr" is a format name, not an extension; the JPEG names are those
 * OpenImageIO gives its writer. */
const char *const exr_formats[] = {"exr", "openexr", nullptr}, *const exr_exts[] = {"exr", nullptr};
const char *const png_names[] = {"png", nullptr};
const char *const jpeg_names[] = {"jpeg", "jpg", "jpe", "jif", "jfif", "jfi", nullptr};
const char *const ktx2_names[] = {"ktx2", nullptr}, *const ktx1_names[] = {"ktx", nullptr};
const char *const dds_names[] = {"dds", nullptr};
const char *const pfm_names[] = {"pfm", nullptr};
const char *const ppm_names[] = {"ppm", "pgm", "pnm", nullptr};
const char *const no_names[] = {nullptr};

const Codec codecs[] = {
    {"openexr", exr_formats, exr_exts, wp__exr_read, wp__exr_write, wp__exr_type, nullptr},
    {"png", png_names, png_names, wp__png_read, png_write, wp__png_type, nullptr},
    {"jpeg", jpeg_names, jpeg_names, wp__jpeg_read, wp__jpeg_write, jpeg_type, nullptr},
    {"ktx", ktx2_names, ktx2_names, wp__ktx_read, one_level<wp__ktx2_write>, gpu_type,
     wp__ktx2_write},
    {"ktx", ktx1_names, ktx1_names, wp__ktx_read, one_level<wp__ktx1_write>, gpu_type,
     wp__ktx1_write},
    {"wp-dds", dds_names, dds_names, wp__dds_read, one_level<wp__dds_write>, gpu_type,
     wp__dds_write},
    {"pfm", pfm_names, pfm_names, wp__pnm_read, pfm_write, pfm_type, nullptr},
    {"ppm", ppm_names, ppm_names, wp__pnm_read, ppm_write, wp__pnm_type, nullptr},
    /* Read only (io_tiff.c): no name selects it for writing. */
    {"tiff", no_names, no_names, wp__tiff_read, nullptr, nullptr, nullptr},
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

/* What an output name stands for: a new or an existing regular file (the
 * one a chain of symbolic links ends at, so that the link stays a link and
 * its target is replaced), or a stream (a FIFO or a character device),
 * written to as it is, as a shell redirection writes to it. */
struct Target {
    std::string path, dir; /* the file, and its directory with its '/' ("" for .) */
    enum Kind { NEW, REGULAR, STREAM } kind = NEW;
    struct stat st = {};
};

wp_status cant_create(wp_error *err, const char *name, int e)
{
    return wp_error_set(err, WP_ERR_CANTCREATE, "%s: %s", name, std::strerror(e));
}

std::string dir_of(const std::string &path)
{
    size_t slash = path.rfind('/');
    return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

/* Follows path's symbolic links and checks what it ends at as a shell
 * redirection would before writing: a directory, a block device or a
 * socket is refused, a file or directory the user may not write too
 * (WP_ERR_CANTCREATE). Nothing is opened. */
wp_status resolve_target(const char *path, Target &t, wp_error *err)
{
    t.path = path;
    for (int hops = 0;; hops++) {
        if (hops > 40)
            return cant_create(err, path, ELOOP);
        if (::lstat(t.path.c_str(), &t.st) != 0) {
            if (errno != ENOENT)
                return cant_create(err, path, errno);
            t.kind = Target::NEW;
            break;
        }
        if (!S_ISLNK(t.st.st_mode)) {
            t.kind = S_ISREG(t.st.st_mode) ? Target::REGULAR : Target::STREAM;
            break;
        }
        char link[4096];
        ssize_t n = ::readlink(t.path.c_str(), link, sizeof link);
        if (n < 0 || (size_t)n >= sizeof link)
            return cant_create(err, path, n < 0 ? errno : ENAMETOOLONG);
        std::string to(link, (size_t)n);
        t.path = to[0] == '/' ? to : dir_of(t.path) + to;
    }
    t.dir = dir_of(t.path);
    std::string base = t.path.substr(t.dir.size());
    if (base.empty() || base == "." || base == ".." || S_ISDIR(t.st.st_mode))
        return cant_create(err, path, EISDIR);
    if (t.kind == Target::STREAM) {
        if (S_ISBLK(t.st.st_mode))
            return wp_error_set(err, WP_ERR_CANTCREATE,
                                "%s: a block device: refusing to write an image over it",
                                path);
        if (S_ISSOCK(t.st.st_mode))
            return wp_error_set(err, WP_ERR_CANTCREATE, "%s: a socket", path);
    }
    if (t.kind != Target::NEW &&
        ::faccessat(AT_FDCWD, t.path.c_str(), W_OK, AT_EACCESS) != 0)
        return cant_create(err, path, errno);
    /* A file is replaced by a new one made in its directory. */
    if (t.kind != Target::STREAM &&
        ::faccessat(AT_FDCWD, t.dir.empty() ? "." : t.dir.c_str(), W_OK | X_OK,
                    AT_EACCESS) != 0)
        return cant_create(err, path, errno);
    return WP_OK;
}

/* The format a stream gets: the one asked for, else the name's when it
 * has a known extension, else EXR (as for a pipe). */
const char *stream_format(const wp_write_options &opt, const char *path)
{
    if (opt.format)
        return opt.format;
    const char *slash = path ? std::strrchr(path, '/') : nullptr;
    const char *dot = path ? std::strrchr(slash ? slash + 1 : path, '.') : nullptr;
    return dot && dot[1] ? dot + 1 : "openexr";
}

/* A binary image is never written to a terminal (unless asked). */
wp_status refuse_terminal(int fd, const wp_write_options &opt, const char *name,
                          wp_error *err)
{
    if (!opt.allow_terminal && ::isatty(fd))
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: refusing to write binary image data to a "
                            "terminal",
                            name);
    return WP_OK;
}

/* Encodes img into memory and writes it to fd (standard output, a FIFO, a
 * device) once complete. */
wp_status write_stream(const wp_image *img, int fd, const char *fmt,
                       const wp_write_options &opt, const char *name, wp_error *err)
{
    if (refuse_terminal(fd, opt, name, err) != WP_OK)
        return WP_ERR_CANTCREATE;
    if (const Codec *c = writer_codec(fmt, nullptr))
        return c->write(img, &opt, true, fd, name, err);
    const wp__oiio_api *oiio = wp__oiio(name, err);
    if (!oiio)
        return WP_ERR_CONFIG;
    return oiio->encode(img, fmt, &opt, true, fd, nullptr, name, err);
}

wp_status write_stdout(const wp_image *img, const wp_write_options &opt,
                       wp_error *err)
{
    if (!wp__turn_write())
        return wp_error_set(err, WP_ERR_IO, "<stdout>: not written: an earlier frame failed");
    std::fflush(stdout);
    return write_stream(img, 1, opt.format ? opt.format : "openexr", opt, "<stdout>", err);
}

/* Opens a stream target for writing (a FIFO waits for its reader, as it
 * does for the shell). */
int open_stream(const Target &t, const char *path, wp_error *err)
{
    int fd;
    do
        fd = ::open(t.path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    while (fd < 0 && errno == EINTR);
    if (fd < 0)
        cant_create(err, path, errno);
    return fd;
}

/* The temporary files made for one set of outputs, renamed together. */
struct Pending {
    std::string tmp, path, dir;
    void (*hook)(void *, const char *, bool);
    void *user;
};

} // namespace

extern "C" bool wp__io_allowed(const unsigned char *b, size_t n)
{
    return sniff_format(b, n) != nullptr;
}

extern "C" wp_status wp__io_not_allowed(const char *name, wp_error *err)
{
    return not_allowed(name, err);
}

struct wp_output_set {
    std::vector<Pending> items;
};

namespace {

void fsync_dir(const std::string &dir)
{
    int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)::fsync(dfd);
        ::close(dfd);
    }
}

/* A unique temporary file beside a target (named like it, with its
 * extension, so that a writer choosing its format by name sees the same
 * one; shortened where the name would not fit), which commit() gives the
 * target's mode and owner, fsyncs and renames over the target (or hands
 * to opt.set, to be renamed with the others); until then the destructor
 * removes it. The caller's temp_file hook knows its name while it exists,
 * so that a tool's signal handler can remove it too. */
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
                opt_.temp_file(opt_.temp_user, name_.c_str(), false);
        }
    }
    TempFile(const TempFile &) = delete;
    TempFile &operator=(const TempFile &) = delete;

    /* Creates the file for a target that resolve_target accepted
     * (WP_ERR_CANTCREATE). */
    wp_status create(const Target &t, const char *path, wp_error *err)
    {
        t_ = t;
        name_of_ = path;
        std::string base = t.path.substr(t.dir.size());
        size_t dot = base.rfind('.');
        std::string ext = dot == std::string::npos || dot == 0 ? "" : base.substr(dot);
        long max = ::pathconf(t.dir.empty() ? "." : t.dir.c_str(), _PC_NAME_MAX);
        size_t room = (size_t)(max > 0 ? max : 255);
        /* "." + base + ".XXXXXX" + ext must fit in a name. */
        if (ext.size() + 8 >= room)
            ext.clear();
        if (1 + base.size() + 7 + ext.size() > room)
            base.resize(room - 8 - ext.size());
        std::string tmpl = t.dir + "." + base + ".XXXXXX" + ext;
        std::vector<char> tmp(tmpl.begin(), tmpl.end());
        tmp.push_back('\0');
        fd_ = ::mkostemps(tmp.data(), (int)ext.size(), O_CLOEXEC);
        if (fd_ < 0)
            return cant_create(err, path, errno);
        name_ = tmp.data();
        if (opt_.temp_file)
            opt_.temp_file(opt_.temp_user, name_.c_str(), true);
        return WP_OK;
    }
    int fd() const { return fd_; }
    const char *name() const { return name_.c_str(); }

    wp_status commit(wp_error *err)
    {
        const char *path = name_of_.c_str();
        mode_t mode = (mode_t)wp__new_file_mode();
        if (t_.kind == Target::REGULAR) {
            /* The replaced file's owner (as root) and mode; set-id bits only
             * where the owner is the same. */
            mode = t_.st.st_mode & 0777;
            struct stat now;
            if ((t_.st.st_uid != ::geteuid() || t_.st.st_gid != ::getegid()) &&
                ::fchown(fd_, t_.st.st_uid, t_.st.st_gid) != 0) {
                /* not ours to give away: the new file stays the user's */
            }
            if (::fstat(fd_, &now) == 0 && now.st_uid == t_.st.st_uid &&
                now.st_gid == t_.st.st_gid)
                mode = t_.st.st_mode & 07777;
        }
        if (::fchmod(fd_, mode) != 0 || ::fsync(fd_) != 0)
            return wp__write_failed(err, path, errno);
        int rc = ::close(fd_);
        fd_ = -1;
        if (rc != 0)
            return wp__write_failed(err, path, errno);
        Pending p = {name_, t_.path, t_.dir, opt_.temp_file, opt_.temp_user};
        if (opt_.set) {
            opt_.set->items.push_back(p);
            name_.clear();
            return WP_OK;
        }
        if (::rename(name_.c_str(), t_.path.c_str()) != 0)
            return wp_error_set(err, WP_ERR_IO, "%s: %s", path, std::strerror(errno));
        if (opt_.temp_file)
            opt_.temp_file(opt_.temp_user, name_.c_str(), false);
        name_.clear();
        /* Make the rename durable too; a failure here loses nothing written. */
        fsync_dir(t_.dir);
        return WP_OK;
    }

  private:
    const wp_write_options &opt_;
    Target t_;
    std::string name_of_, name_;
    int fd_ = -1;
};

/* Writes an output through write(fd, tname): a stream target directly
 * (stream(fd) given the opened stream), a file through a TempFile. */
template <class File, class Stream>
wp_status write_target(const char *path, const wp_write_options &opt, wp_error *err,
                       File file, Stream stream)
{
    Target t;
    wp_status s = resolve_target(path, t, err);
    if (s != WP_OK)
        return s;
    if (t.kind == Target::STREAM) {
        int fd = open_stream(t, path, err);
        if (fd < 0)
            return WP_ERR_CANTCREATE;
        s = stream(fd);
        if (::close(fd) != 0 && s == WP_OK)
            s = wp__write_failed(err, path, errno);
        return s;
    }
    TempFile tmp(opt);
    if ((s = tmp.create(t, path, err)) != WP_OK)
        return s;
    s = file(tmp.fd(), tmp.name());
    return s != WP_OK ? s : tmp.commit(err);
}

wp_status write_file(const wp_image *img, const char *path,
                     const wp_write_options &opt, wp_error *err)
{
    return write_target(
        path, opt, err,
        [&](int fd, const char *tname) -> wp_status {
            if (const Codec *c = writer_codec(opt.format, path))
                return c->write(img, &opt, false, fd, path, err);
            const wp__oiio_api *oiio = wp__oiio(path, err);
            if (!oiio)
                return WP_ERR_CONFIG;
            return oiio->encode(img, opt.format ? opt.format : path, &opt, false, fd,
                                tname, path, err);
        },
        [&](int fd) { return write_stream(img, fd, stream_format(opt, path), opt, path, err); });
}

/* What the output checks say about a format: a format we cannot write
 * (WP_ERR_CANTCREATE). */
wp_status check_format(const char *format, const char *path, const char *name,
                       wp_error *err)
{
    const char *what = format ? format : path;
    if (writer_codec(format, path))
        return WP_OK;
    const wp__oiio_api *oiio = wp__oiio(name, err);
    if (!oiio)
        return WP_ERR_CONFIG;
    if (oiio->output_type(what, WP_TYPE_FLOAT) == WP_TYPE_UNKNOWN)
        return format ? wp_error_set(err, WP_ERR_CANTCREATE,
                                     "%s: cannot write format '%s'", name, format)
                      : wp_error_set(err, WP_ERR_CANTCREATE,
                                     "%s: cannot write files of this kind", name);
    return WP_OK;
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

/* Runs f(name, options) for an output path with the caller's options
 * (defaults for NULL), exceptions stopped. */
template <class F>
wp_status guarded_write(const char *path, const wp_write_options *opt, wp_error *err, F f)
{
    const char *name = is_stdio(path) ? "<stdout>" : path;
    return wp__guarded(name, err, [&]() -> wp_status {
        wp_write_options o;
        wp_write_options_init(&o);
        if (opt)
            o = *opt;
        return f(name, o);
    });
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
    opt->set = nullptr;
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
    return guarded_write(path, opt, err, [&](const char *name, const wp_write_options &o) -> wp_status {
        wp_status s = check_image(img, err);
        if (s != WP_OK)
            return wp_error_prefix(err, name);
        return is_stdio(path) ? write_stdout(img, o, err)
                              : write_file(img, path, o, err);
    });
}

wp_status wp_output_check(const char *path, bool image, const wp_write_options *opt,
                          wp_error *err)
{
    return guarded_write(path, opt, err, [&](const char *name, const wp_write_options &o) -> wp_status {
        if (is_stdio(path)) {
            if (refuse_terminal(1, o, name, err) != WP_OK)
                return WP_ERR_CANTCREATE;
            return !image ? WP_OK : check_format(o.format ? o.format : "openexr", path, name, err);
        }
        Target t;
        wp_status s = resolve_target(path, t, err);
        if (s != WP_OK || !image)
            return s;
        if (t.kind == Target::STREAM)
            return check_format(stream_format(o, path), nullptr, name, err);
        return check_format(o.format, path, name, err);
    });
}

wp_status wp_output_write_bytes(const void *data, size_t size, const char *path,
                                const wp_write_options *opt, wp_error *err)
{
    return guarded_write(path, opt, err, [&](const char *name, const wp_write_options &o) -> wp_status {
        if (is_stdio(path)) {
            std::fflush(stdout);
            return wp__write_bytes(1, data, size, name, err);
        }
        auto bytes = [&](int fd) { return wp__write_bytes(fd, data, size, path, err); };
        return write_target(path, o, err, [&](int fd, const char *) { return bytes(fd); },
                            bytes);
    });
}

wp_status wp_output_set_create(wp_output_set **out, wp_error *err)
{
    *out = nullptr;
    return wp__guarded("output set", err, [&]() -> wp_status {
        *out = new wp_output_set;
        return WP_OK;
    });
}

namespace {

/* A hard link to an existing target beside it (".NAME.XXXXXX.old"), the
 * target staying in place; "" when the target does not exist. False
 * (errno set) when it exists but cannot be linked. */
bool link_aside(const Pending &p, std::string &backup)
{
    backup.clear();
    struct stat st;
    if (::lstat(p.path.c_str(), &st) != 0)
        return errno == ENOENT;
    if (S_ISDIR(st.st_mode))
        return true; /* the rename over it fails, touching nothing */
    if (!S_ISREG(st.st_mode)) {
        errno = EEXIST; /* it became a FIFO, a device, ...: never replaced */
        return false;
    }
    std::string base = p.path.substr(p.dir.size());
    long max = ::pathconf(p.dir.empty() ? "." : p.dir.c_str(), _PC_NAME_MAX);
    size_t room = (size_t)(max > 0 ? max : 255);
    if (1 + base.size() + 11 > room)
        base.resize(room - 12);
    for (unsigned k = 0; k < 100; k++) {
        char suffix[16];
        std::snprintf(suffix, sizeof suffix, ".%06x.old",
                      (unsigned)((unsigned)::getpid() * 2654435761u + k * 40503u) & 0xffffff);
        backup = p.dir + "." + base + suffix;
        if (::link(p.path.c_str(), backup.c_str()) == 0) {
            if (p.hook)
                p.hook(p.user, backup.c_str(), true);
            return true;
        }
        if (errno != EEXIST)
            break;
    }
    int e = errno;
    backup.clear();
    errno = e;
    return false;
}

void drop_backup(const Pending &p, const std::string &backup)
{
    if (backup.empty())
        return;
    ::unlink(backup.c_str());
    if (p.hook)
        p.hook(p.user, backup.c_str(), false);
}

} // namespace

/* All or nothing: every existing target gets a hard link beside it
 * first; then the files are renamed in order; when a rename fails, the
 * ones already renamed are undone (the old file linked back, a new name
 * removed), so every target is as it was, and the rest are removed (by
 * destroy). The links go at the end. */
wp_status wp_output_set_commit(wp_output_set *set, wp_error *err)
{
    std::vector<Pending> &items = set->items;
    std::vector<std::string> backups(items.size());
    wp_status s = WP_OK;
    size_t linked = 0, done = 0;
    for (; linked < items.size(); linked++)
        if (!link_aside(items[linked], backups[linked])) {
            s = wp_error_set(err, WP_ERR_IO, "%s: %s (keeping the old file aside)",
                             items[linked].path.c_str(), std::strerror(errno));
            break;
        }
    for (; s == WP_OK && done < items.size(); done++) {
        const Pending &p = items[done];
        if (::rename(p.tmp.c_str(), p.path.c_str()) != 0) {
            s = wp_error_set(err, WP_ERR_IO, "%s: %s (no file of the set replaced)",
                             p.path.c_str(), std::strerror(errno));
            break;
        }
        if (p.hook)
            p.hook(p.user, p.tmp.c_str(), false);
    }
    if (s != WP_OK)
        while (done > 0) {
            const Pending &p = items[--done];
            const std::string &b = backups[done];
            if (b.empty() ? ::unlink(p.path.c_str()) : ::rename(b.c_str(), p.path.c_str()))
                continue; /* nothing more to do than try the others */
            if (!b.empty() && p.hook)
                p.hook(p.user, b.c_str(), false);
            backups[done].clear();
        }
    std::vector<std::string> dirs;
    for (size_t i = 0; i < items.size(); i++) {
        drop_backup(items[i], backups[i]);
        if (std::find(dirs.begin(), dirs.end(), items[i].dir) == dirs.end())
            dirs.push_back(items[i].dir);
    }
    if (s == WP_OK)
        items.clear();
    for (const std::string &d : dirs)
        fsync_dir(d);
    return s;
}

void wp_output_set_destroy(wp_output_set *set)
{
    if (!set)
        return;
    for (const Pending &p : set->items) {
        ::unlink(p.tmp.c_str());
        if (p.hook)
            p.hook(p.user, p.tmp.c_str(), false);
    }
    delete set;
}

bool wp_io_holds_alpha(const char *path, const char *format)
{
    const char *fmt = format ? format : (is_stdio(path) ? "openexr" : nullptr);
    if (const Codec *c = writer_codec(fmt, path))
        return c != &codecs[2]; /* JPEG */
    const wp__oiio_api *oiio = wp__oiio(fmt ? fmt : path, nullptr);
    return !oiio || oiio->holds_alpha(fmt ? fmt : path);
}

bool wp_io_holds_tags(const char *path, const char *format)
{
    const char *fmt = format ? format : (is_stdio(path) ? "openexr" : nullptr);
    if (const Codec *c = writer_codec(fmt, path))
        return c != &codecs[5] && c != &codecs[6] && c != &codecs[7]; /* DDS, PFM, PPM */
    static const char *const keep[] = {"tif", "tiff", "hdr", "rgbe", nullptr};
    return names_format(fmt, path, keep);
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

const char *wp_io_cube_layout(const char *path, const char *format)
{
    const Codec *c = writer_codec(format, path);
    return c && c->write_levels ? "1x6" : nullptr;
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
    const Codec *c = writer_codec(opt.format, path);
    if (c && c->write_levels) { /* exactly the levels given, written in one go */
        auto to = [&](int fd) -> wp_status {
            const char *name = fd == 1 ? "<stdout>" : path;
            if (refuse_terminal(fd, opt, name, err) != WP_OK)
                return WP_ERR_CANTCREATE;
            return c->write_levels(levels, (size_t)n, &opt, fd, name, err);
        };
        if (is_stdio(path)) {
            std::fflush(stdout);
            return to(1);
        }
        return write_target(path, opt, err, [&](int fd, const char *) { return to(fd); }, to);
    }
    const char *fmt = opt.format ? opt.format : is_stdio(path) ? "openexr" : nullptr;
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
    /* Into fd, a file that tname also names. */
    auto file = [&](int fd, const char *tname) -> wp_status {
        if (is_exr(fmt, path))
            return wp__exr_write_mipmap(all.data(), all.size(), &opt, fd, path, err);
        const wp__oiio_api *oiio = wp__oiio(path, err);
        if (!oiio)
            return WP_ERR_CONFIG;
        return oiio->write_mipmap(all.data(), all.size(), fmt ? fmt : path, tname, &opt,
                                  path, err);
    };
    /* A tiled file is written by seeking: for a stream, into a file in
     * $TMPDIR that has no name (nothing to leave behind, whatever kills
     * us), copied to the stream once complete. */
    auto stream = [&](int out) -> wp_status {
        const char *name = out == 1 ? "<stdout>" : path;
        if (refuse_terminal(out, opt, name, err) != WP_OK)
            return WP_ERR_CANTCREATE;
        const char *dir = std::getenv("TMPDIR");
        std::string d = dir && *dir ? dir : "/tmp";
        int fd = ::open(d.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
        if (fd < 0) {
            std::string tmpl = d + "/worldproj.XXXXXX";
            std::vector<char> t(tmpl.begin(), tmpl.end());
            t.push_back('\0');
            fd = ::mkostemp(t.data(), O_CLOEXEC);
            if (fd >= 0)
                ::unlink(t.data());
        }
        if (fd < 0)
            return cant_create(err, d.c_str(), errno);
        std::string tname = "/proc/self/fd/" + std::to_string(fd);
        wp_status s = file(fd, tname.c_str());
        std::vector<unsigned char> buf((size_t)1 << 20);
        for (off_t at = 0; s == WP_OK;) {
            ssize_t got = ::pread(fd, buf.data(), buf.size(), at);
            if (got < 0 && errno == EINTR)
                continue;
            if (got < 0)
                s = wp__write_failed(err, d.c_str(), errno);
            if (got <= 0)
                break;
            s = wp__write_bytes(out, buf.data(), (size_t)got, name, err);
            at += got;
        }
        ::close(fd);
        return s;
    };
    if (is_stdio(path)) {
        std::fflush(stdout);
        return stream(1);
    }
    return write_target(path, opt, err, file, stream);
}

} // namespace

extern "C" wp_status wp_image_write_mipmap(wp_image *const levels[], int n,
                                           const char *path,
                                           const wp_write_options *opt,
                                           wp_error *err)
{
    return guarded_write(path, opt, err, [&](const char *name, const wp_write_options &o) -> wp_status {
        if (n < 1)
            return wp_error_set(err, WP_ERR_USAGE, "%s: no levels to write", name);
        for (int i = 0; i < n; i++)
            if (check_image(levels[i], err) != WP_OK)
                return wp_error_prefix(err, name);
        return write_mipmap(levels, n, path, o, err);
    });
}
