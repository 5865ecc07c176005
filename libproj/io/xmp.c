/* xmp.c — metadata as text: XMP packets (Adobe's Extensible Metadata
 * Platform, ISO 16684-1), the one writer and reader every format that
 * carries XMP shares: JPEG (an APP1 segment), PNG (an iTXt chunk
 * "XML:com.adobe.xmp") and TIFF (tag 700, XMLPacket); and the same tags as
 * Radiance HDR header lines (at the end).
 *
 * Written: for a latitude-longitude panorama ("envmap" = "latlong") the
 * GPano fields of Google's Photo Sphere XMP (ProjectionType
 * equirectangular, UsePanoramaViewer, the full panorama's size and the
 * cropped area, here the whole image, and the pose when the image has
 * one), which Google Photos, Facebook and
 * panorama viewers read; and, where the format has no other place for
 * them, the image's own tags ("envmap" and every "worldproj:*" attribute)
 * as attributes of one rdf:Description in worldproj's namespace
 * (WP__XMP_NS), so that a half cube written as JPEG or TIFF says so when
 * read back.
 *
 * Read: a tolerant scanner, not a validating XML parser. It walks the
 * markup once, binds prefixes to namespaces as xmlns attributes declare
 * them (the last binding of a prefix wins: XMP writers declare each
 * prefix once), and takes the properties of the two namespaces it knows
 * in either of RDF's simple forms, an attribute (GPano:X="v") or an
 * element with text (<GPano:X>v</GPano:X>). Everything else is skipped.
 * The input is untrusted (tests/fuzz/fuzz_meta.c): every access is within
 * len, nothing needs a terminating NUL, and damaged markup ends the scan
 * with what was found before it.
 */
#include "io/io_private.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#define GPANO_NS "http://ns.google.com/photos/1.0/panorama/"

/* The GPano fields kept on reading (meta "GPano:<field>"). */
static const char *const gpano_fields[] = {
    "ProjectionType",
    "UsePanoramaViewer",
    "FullPanoWidthPixels",
    "FullPanoHeightPixels",
    "CroppedAreaImageWidthPixels",
    "CroppedAreaImageHeightPixels",
    "CroppedAreaLeftPixels",
    "CroppedAreaTopPixels",
    "PoseHeadingDegrees",
    "PosePitchDegrees",
    "PoseRollDegrees",
};

/* ---- writing ---------------------------------------------------------- */

typedef struct buf {
    char *p;
    size_t n, size;
    bool failed;
} buf;

static void put(buf *b, const char *s, size_t n)
{
    if (b->failed)
        return;
    if (b->n + n + 1 > b->size) {
        size_t size = b->size ? b->size : 1024;
        while (b->n + n + 1 > size)
            size *= 2;
        char *p = realloc(b->p, size);
        if (!p) {
            b->failed = true;
            return;
        }
        b->p = p;
        b->size = size;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}

static void puts_(buf *b, const char *s)
{
    put(b, s, strlen(s));
}

/* An attribute value: the markup characters as entities, line breaks and
 * tabs as character references (kept by attribute normalisation), other
 * control characters (not allowed in XML 1.0) dropped. */
static void put_value(buf *b, const char *v)
{
    for (; *v; v++) {
        unsigned char c = (unsigned char)*v;
        char ref[8];
        if (c == '&')
            puts_(b, "&amp;");
        else if (c == '<')
            puts_(b, "&lt;");
        else if (c == '>')
            puts_(b, "&gt;");
        else if (c == '"')
            puts_(b, "&quot;");
        else if (c == '\t' || c == '\n' || c == '\r') {
            snprintf(ref, sizeof ref, "&#x%X;", c);
            puts_(b, ref);
        } else if (c >= 0x20)
            put(b, v, 1);
    }
}

/* An XML name's characters (ASCII only: our tags are ASCII). */
static bool name_char(unsigned char c, bool first)
{
    if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_')
        return true;
    return !first && ((c >= '0' && c <= '9') || c == '-' || c == '.');
}

static bool xml_name(const char *s)
{
    if (!*s)
        return false;
    for (const char *p = s; *p; p++)
        if (!name_char((unsigned char)*p, p == s))
            return false;
    return true;
}

static void attr(buf *b, const char *name, const char *value)
{
    puts_(b, "\n    ");
    puts_(b, name);
    puts_(b, "=\"");
    put_value(b, value);
    puts_(b, "\"");
}

wp_status wp__xmp_make(const wp_image *img, bool tags, char **out, size_t *len,
                       wp_error *err)
{
    *out = NULL;
    *len = 0;
    const char *envmap = wp_meta_get(&img->meta, "envmap");
    bool gpano = envmap && strcmp(envmap, "latlong") == 0;
    int own = 0;
    for (int i = 0; tags && i < img->meta.count; i++)
        own += strncmp(img->meta.attr[i].name, "worldproj:", 10) == 0 &&
               xml_name(img->meta.attr[i].name + 10);
    if (tags && envmap)
        own++;
    if (!gpano && !own)
        return WP_OK;
    buf b = {0};
    puts_(&b, "<?xpacket begin=\"\xEF\xBB\xBF\" id=\"W5M0MpCehiHzreSzNTczkc9d\"?>\n"
              "<x:xmpmeta xmlns:x=\"adobe:ns:meta/\">\n"
              " <rdf:RDF xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\">\n"
              "  <rdf:Description rdf:about=\"\"");
    if (gpano)
        attr(&b, "xmlns:GPano", GPANO_NS);
    if (own)
        attr(&b, "xmlns:worldproj", WP__XMP_NS);
    if (gpano) {
        char w[16], h[16];
        snprintf(w, sizeof w, "%d", img->width);
        snprintf(h, sizeof h, "%d", img->height);
        attr(&b, "GPano:ProjectionType", "equirectangular");
        attr(&b, "GPano:UsePanoramaViewer", "True");
        attr(&b, "GPano:FullPanoWidthPixels", w);
        attr(&b, "GPano:FullPanoHeightPixels", h);
        attr(&b, "GPano:CroppedAreaImageWidthPixels", w);
        attr(&b, "GPano:CroppedAreaImageHeightPixels", h);
        attr(&b, "GPano:CroppedAreaLeftPixels", "0");
        attr(&b, "GPano:CroppedAreaTopPixels", "0");
        /* The pose a rotated output carries (envmap.c). */
        for (int i = 0; i < 3; i++) {
            static const char *const pose[3] = {"GPano:PoseHeadingDegrees",
                                                "GPano:PosePitchDegrees",
                                                "GPano:PoseRollDegrees"};
            const char *v = wp_meta_get(&img->meta, pose[i]);
            if (v)
                attr(&b, pose[i], v);
        }
    }
    if (tags && envmap)
        attr(&b, "worldproj:envmap", envmap);
    for (int i = 0; tags && i < img->meta.count; i++)
        if (strncmp(img->meta.attr[i].name, "worldproj:", 10) == 0 &&
            xml_name(img->meta.attr[i].name + 10))
            attr(&b, img->meta.attr[i].name, img->meta.attr[i].value);
    puts_(&b, "/>\n </rdf:RDF>\n</x:xmpmeta>\n<?xpacket end=\"w\"?>");
    if (b.failed) {
        free(b.p);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    }
    *out = b.p;
    *len = b.n;
    return WP_OK;
}

/* ---- reading ---------------------------------------------------------- */

#define MAX_PREFIXES 16
#define MAX_PROPS 64
#define PREFIX_SIZE 32
#define LOCAL_SIZE (WP_META_NAME_SIZE - 10) /* room for "worldproj:" */

typedef struct prop {
    char prefix[PREFIX_SIZE];
    char local[LOCAL_SIZE];
    char value[WP_META_VALUE_SIZE];
} prop;

typedef struct scan {
    const char *s;
    size_t n, i;
    struct {
        char prefix[PREFIX_SIZE];
        int ns; /* 1 GPano, 2 worldproj, 0 another */
    } bind[MAX_PREFIXES];
    int binds;
    prop *props;
    int count;
} scan;

static bool space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

/* Copies [a, a+n) into dst (size dst_size) with entities and character
 * references decoded; false when it does not fit. */
static bool decode(const char *a, size_t n, char *dst, size_t dst_size)
{
    static const struct {
        const char *name, *text;
    } ent[] = {{"amp;", "&"}, {"lt;", "<"}, {"gt;", ">"}, {"quot;", "\""}, {"apos;", "'"}};
    size_t o = 0;
    for (size_t i = 0; i < n;) {
        char c = a[i];
        char tmp[5];
        size_t tl = 1, used = 1;
        tmp[0] = c;
        if (c == '&') {
            bool done = false;
            for (size_t e = 0; e < sizeof ent / sizeof ent[0] && !done; e++) {
                size_t el = strlen(ent[e].name);
                if (n - i - 1 >= el && memcmp(a + i + 1, ent[e].name, el) == 0) {
                    tmp[0] = ent[e].text[0];
                    used = el + 1;
                    done = true;
                }
            }
            if (!done && n - i > 2 && a[i + 1] == '#') {
                bool hex = a[i + 2] == 'x';
                size_t j = i + 2 + hex;
                unsigned long v = 0;
                while (j < n && j - i < 12 &&
                       ((a[j] >= '0' && a[j] <= '9') ||
                        (hex && ((a[j] | 32) >= 'a' && (a[j] | 32) <= 'f')))) {
                    int d = a[j] <= '9' ? a[j] - '0' : (a[j] | 32) - 'a' + 10;
                    v = v * (hex ? 16 : 10) + (unsigned long)d;
                    j++;
                }
                if (j < n && a[j] == ';' && v > 0 && v < 0x110000) {
                    used = j + 1 - i;
                    if (v < 0x80)
                        tmp[0] = (char)v, tl = 1;
                    else if (v < 0x800)
                        tmp[0] = (char)(0xC0 | (v >> 6)), tmp[1] = (char)(0x80 | (v & 63)), tl = 2;
                    else if (v < 0x10000)
                        tmp[0] = (char)(0xE0 | (v >> 12)),
                        tmp[1] = (char)(0x80 | ((v >> 6) & 63)),
                        tmp[2] = (char)(0x80 | (v & 63)), tl = 3;
                    else
                        tmp[0] = (char)(0xF0 | (v >> 18)),
                        tmp[1] = (char)(0x80 | ((v >> 12) & 63)),
                        tmp[2] = (char)(0x80 | ((v >> 6) & 63)),
                        tmp[3] = (char)(0x80 | (v & 63)), tl = 4;
                }
            }
        }
        if (o + tl >= dst_size)
            return false;
        memcpy(dst + o, tmp, tl);
        o += tl;
        i += used;
    }
    dst[o] = '\0';
    return true;
}

/* A name at s->i: its prefix (may be empty) and local part; false when
 * there is none or it is too long to be one we keep. */
static bool read_name(scan *s, char *prefix, char *local)
{
    size_t a = s->i, colon = 0;
    while (s->i < s->n && !space(s->s[s->i]) && s->s[s->i] != '=' && s->s[s->i] != '>' &&
           s->s[s->i] != '/' && s->s[s->i] != '<') {
        if (s->s[s->i] == ':' && !colon)
            colon = s->i;
        s->i++;
    }
    size_t n = s->i - a;
    if (n == 0)
        return false;
    size_t pl = colon ? colon - a : 0;
    size_t ll = colon ? n - pl - 1 : n;
    if (pl >= PREFIX_SIZE || ll >= LOCAL_SIZE) {
        prefix[0] = local[0] = '\0';
        return true; /* a name, but none of ours */
    }
    memcpy(prefix, s->s + a, pl);
    prefix[pl] = '\0';
    memcpy(local, s->s + a + (colon ? pl + 1 : 0), ll);
    local[ll] = '\0';
    return true;
}

static void add_prop(scan *s, const char *prefix, const char *local, const char *a,
                     size_t n)
{
    if (s->count >= MAX_PROPS || !prefix[0] || !local[0])
        return;
    prop *p = &s->props[s->count];
    if (!decode(a, n, p->value, sizeof p->value))
        return;
    snprintf(p->prefix, sizeof p->prefix, "%s", prefix);
    snprintf(p->local, sizeof p->local, "%s", local);
    s->count++;
}

static void bind(scan *s, const char *prefix, const char *uri)
{
    int ns = strcmp(uri, GPANO_NS) == 0 ? 1 : strcmp(uri, WP__XMP_NS) == 0 ? 2 : 0;
    int k = 0;
    while (k < s->binds && strcmp(s->bind[k].prefix, prefix) != 0)
        k++;
    if (k == MAX_PREFIXES || strlen(prefix) >= PREFIX_SIZE)
        return;
    if (k == s->binds)
        s->binds++;
    memcpy(s->bind[k].prefix, prefix, strlen(prefix) + 1);
    s->bind[k].ns = ns;
}

/* One start tag after its '<' and name: its attributes, up to and past
 * '>'; *empty for "/>". False at the end of the input. */
static bool attributes(scan *s, bool *empty)
{
    *empty = false;
    for (;;) {
        while (s->i < s->n && space(s->s[s->i]))
            s->i++;
        if (s->i >= s->n)
            return false;
        char c = s->s[s->i];
        if (c == '>') {
            s->i++;
            return true;
        }
        if (c == '/') {
            s->i++;
            if (s->i < s->n && s->s[s->i] == '>') {
                s->i++;
                *empty = true;
                return true;
            }
            continue;
        }
        char prefix[PREFIX_SIZE], local[LOCAL_SIZE];
        if (!read_name(s, prefix, local)) {
            s->i++; /* stray markup: step over it */
            continue;
        }
        while (s->i < s->n && space(s->s[s->i]))
            s->i++;
        if (s->i >= s->n || s->s[s->i] != '=')
            continue;
        s->i++;
        while (s->i < s->n && space(s->s[s->i]))
            s->i++;
        if (s->i >= s->n || (s->s[s->i] != '"' && s->s[s->i] != '\''))
            continue;
        char q = s->s[s->i++];
        const char *end = memchr(s->s + s->i, q, s->n - s->i);
        if (!end)
            return false;
        size_t a = s->i, n = (size_t)(end - (s->s + a));
        s->i = a + n + 1;
        if (strcmp(prefix, "xmlns") == 0) {
            char uri[256];
            if (decode(s->s + a, n, uri, sizeof uri))
                bind(s, local, uri);
        } else {
            add_prop(s, prefix, local, s->s + a, n);
        }
    }
}

/* Skips past the first occurrence of the NUL-terminated text t. */
static bool skip_past(scan *s, const char *t)
{
    size_t tl = strlen(t);
    while (s->i + tl <= s->n) {
        if (memcmp(s->s + s->i, t, tl) == 0) {
            s->i += tl;
            return true;
        }
        s->i++;
    }
    s->i = s->n;
    return false;
}

static void run(scan *s)
{
    while (s->i < s->n) {
        const char *lt = memchr(s->s + s->i, '<', s->n - s->i);
        if (!lt)
            return;
        s->i = (size_t)(lt - s->s) + 1;
        if (s->i >= s->n)
            return;
        char c = s->s[s->i];
        if (c == '?') {
            skip_past(s, "?>");
            continue;
        }
        if (c == '!') {
            if (s->n - s->i >= 3 && memcmp(s->s + s->i, "!--", 3) == 0)
                skip_past(s, "-->");
            else if (s->n - s->i >= 8 && memcmp(s->s + s->i, "![CDATA[", 8) == 0)
                skip_past(s, "]]>");
            else
                skip_past(s, ">");
            continue;
        }
        if (c == '/') {
            skip_past(s, ">");
            continue;
        }
        char prefix[PREFIX_SIZE], local[LOCAL_SIZE];
        if (!read_name(s, prefix, local))
            continue;
        bool empty;
        if (!attributes(s, &empty))
            return;
        if (empty)
            continue;
        /* Text up to the next markup: the element's value when what
         * follows is its own end tag (a simple property). */
        const char *next = memchr(s->s + s->i, '<', s->n - s->i);
        if (!next)
            return;
        size_t a = s->i, n = (size_t)(next - (s->s + a));
        size_t pl = strlen(prefix), ll = strlen(local), e = a + n;
        if (prefix[0] && s->n - e >= pl + ll + 4 && s->s[e + 1] == '/' &&
            memcmp(s->s + e + 2, prefix, pl) == 0 && s->s[e + 2 + pl] == ':' &&
            memcmp(s->s + e + 3 + pl, local, ll) == 0) {
            while (n && space(s->s[a]))
                a++, n--;
            while (n && space(s->s[a + n - 1]))
                n--;
            add_prop(s, prefix, local, s->s + a, n);
        }
        s->i = e;
    }
}

static int ns_of(const scan *s, const char *prefix)
{
    for (int k = 0; k < s->binds; k++)
        if (strcmp(s->bind[k].prefix, prefix) == 0)
            return s->bind[k].ns;
    return 0;
}

wp_status wp__xmp_read(const char *xml, size_t len, wp_meta *meta, wp_error *err)
{
    scan s = {.s = xml, .n = len};
    s.props = malloc(MAX_PROPS * sizeof *s.props);
    if (!s.props)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    run(&s);
    /* An attribute that does not fit (the list full) is skipped: a file
     * with too many is still an image. */
    wp_status st = WP_OK;
    wp_error ignored;
    (void)err;
    for (int k = 0; k < s.count; k++) {
        const prop *p = &s.props[k];
        char name[WP_META_NAME_SIZE];
        int ns = ns_of(&s, p->prefix);
        if (ns == 1) {
            for (size_t f = 0; f < sizeof gpano_fields / sizeof gpano_fields[0]; f++)
                if (strcmp(p->local, gpano_fields[f]) == 0) {
                    snprintf(name, sizeof name, "GPano:%s", p->local);
                    (void)wp_meta_set(meta, name, p->value, &ignored);
                }
        } else if (ns == 2 && strcmp(p->local, "envmap") == 0) {
            if (strcmp(p->value, "latlong") == 0 || strcmp(p->value, "cube") == 0)
                (void)wp_meta_set(meta, "envmap", p->value, &ignored);
        } else if (ns == 2 && xml_name(p->local)) {
            snprintf(name, sizeof name, "worldproj:%s", p->local);
            (void)wp_meta_set(meta, name, p->value, &ignored);
        }
    }
    free(s.props);
    return st;
}

/* ---- TIFF's tag 700 --------------------------------------------------- */

#define TIFF_XMP 700

static uint32_t get16(const unsigned char *p, bool be)
{
    return be ? (uint32_t)p[0] << 8 | p[1] : (uint32_t)p[1] << 8 | p[0];
}

static uint32_t get32(const unsigned char *p, bool be)
{
    return be ? get16(p, be) << 16 | get16(p + 2, be) : get16(p + 2, be) << 16 | get16(p, be);
}

static void set16(unsigned char *p, uint32_t v, bool be)
{
    p[be ? 0 : 1] = (unsigned char)(v >> 8);
    p[be ? 1 : 0] = (unsigned char)v;
}

static void set32(unsigned char *p, uint32_t v, bool be)
{
    set16(p + (be ? 0 : 2), v >> 16, be);
    set16(p + (be ? 2 : 0), v & 0xffff, be);
}

/* The byte order of a classic TIFF header; false for anything else
 * (BigTIFF included). */
static bool tiff_header(const unsigned char *d, size_t n, bool *be)
{
    if (n < 8)
        return false;
    if (!memcmp(d, "II*\0", 4))
        *be = false;
    else if (!memcmp(d, "MM\0*", 4))
        *be = true;
    else
        return false;
    return true;
}

bool wp__tiff_xmp(const unsigned char *d, size_t n, const char **xml, size_t *len)
{
    bool be;
    if (!tiff_header(d, n, &be))
        return false;
    uint32_t ifd = get32(d + 4, be);
    if (ifd > n || n - ifd < 2)
        return false;
    uint32_t count = get16(d + ifd, be);
    if ((n - ifd - 2) / 12 < count)
        return false;
    for (uint32_t e = 0; e < count; e++) {
        const unsigned char *p = d + ifd + 2 + 12 * e;
        uint32_t type = get16(p + 2, be), c = get32(p + 4, be);
        if (get16(p, be) != TIFF_XMP || (type != 1 && type != 7 && type != 2))
            continue;
        if (c <= 4) {
            *xml = (const char *)p + 8;
            *len = c;
            return true;
        }
        uint32_t off = get32(p + 8, be);
        if (off > n || n - off < c)
            return false;
        *xml = (const char *)d + off;
        *len = c;
        return true;
    }
    return false;
}

static bool pread_all(int fd, void *b, size_t n, off_t at)
{
    for (size_t done = 0; done < n;) {
        ssize_t r = pread(fd, (char *)b + done, n - done, at + (off_t)done);
        if (r <= 0)
            return false;
        done += (size_t)r;
    }
    return true;
}

static bool pwrite_all(int fd, const void *b, size_t n, off_t at)
{
    for (size_t done = 0; done < n;) {
        ssize_t w = pwrite(fd, (const char *)b + done, n - done, at + (off_t)done);
        if (w <= 0)
            return false;
        done += (size_t)w;
    }
    return true;
}

wp_status wp__tiff_set_xmp(int fd, const char *xml, size_t len, const char *name,
                           wp_error *err)
{
    unsigned char h[8];
    bool be;
    off_t end = lseek(fd, 0, SEEK_END);
    if (end < 8 || !pread_all(fd, h, 8, 0))
        return wp_error_set(err, WP_ERR_IO, "%s: the TIFF file written cannot be read", name);
    if (!tiff_header(h, 8, &be))
        return WP_OK; /* BigTIFF (over 4 GiB): without XMP */
    uint32_t ifd = get32(h + 4, be);
    unsigned char c2[2];
    if ((off_t)ifd + 2 > end || !pread_all(fd, c2, 2, ifd))
        return wp_error_set(err, WP_ERR_IO, "%s: damaged TIFF directory", name);
    uint32_t count = get16(c2, be);
    size_t old = 12 * (size_t)count + 4;
    if ((off_t)ifd + 2 + (off_t)old > end)
        return wp_error_set(err, WP_ERR_IO, "%s: damaged TIFF directory", name);
    /* The data, then the new directory (each at an even offset) at the end
     * of the file, and the header pointed at it: the old directory stays
     * as unreferenced bytes, every offset in it still right. */
    off_t data_at = (end + 1) & ~(off_t)1;
    off_t dir_at = (data_at + (off_t)len + 1) & ~(off_t)1;
    if (dir_at + 2 + (off_t)old + 12 > (off_t)0xffffffff)
        return WP_OK; /* no room left in 32-bit offsets: without XMP */
    unsigned char *dir = malloc(2 + old + 12);
    unsigned char *oldd = malloc(old);
    if (!dir || !oldd) {
        free(dir);
        free(oldd);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    }
    wp_status s = WP_OK;
    if (!pread_all(fd, oldd, old, ifd + 2)) {
        s = wp_error_set(err, WP_ERR_IO, "%s: damaged TIFF directory", name);
        goto done;
    }
    uint32_t k = 0;
    bool placed = false;
    unsigned char mine[12];
    set16(mine, TIFF_XMP, be);
    set16(mine + 2, 1, be); /* BYTE, as the XMP specification (part 3) has it */
    set32(mine + 4, (uint32_t)len, be);
    set32(mine + 8, (uint32_t)data_at, be);
    for (uint32_t e = 0; e < count; e++) {
        const unsigned char *p = oldd + 12 * e;
        uint32_t tag = get16(p, be);
        if (tag == TIFF_XMP)
            continue;
        if (tag > TIFF_XMP && !placed) {
            memcpy(dir + 2 + 12 * k++, mine, 12);
            placed = true;
        }
        memcpy(dir + 2 + 12 * k++, p, 12);
    }
    if (!placed)
        memcpy(dir + 2 + 12 * k++, mine, 12);
    set16(dir, k, be);
    memcpy(dir + 2 + 12 * k, oldd + 12 * count, 4); /* the next directory */
    unsigned char at[4];
    set32(at, (uint32_t)dir_at, be);
    static const unsigned char zero[2] = {0, 0};
    if (!pwrite_all(fd, zero, (size_t)(data_at - end), end) ||
        !pwrite_all(fd, xml, len, data_at) ||
        !pwrite_all(fd, zero, (size_t)(dir_at - data_at - (off_t)len), data_at + (off_t)len) ||
        !pwrite_all(fd, dir, 2 + 12 * (size_t)k + 4, dir_at) || !pwrite_all(fd, at, 4, 4))
        s = wp__write_failed(err, name, errno ? errno : EIO);
done:
    free(dir);
    free(oldd);
    return s;
}

/* ---- Radiance HDR header lines ---------------------------------------- */

/* Radiance's header is text lines up to a blank one; a program skips the
 * lines it does not know (Photoshop writes "# Made with Adobe Photoshop",
 * Radiance's tools their command lines). The tags go there as lines
 * "worldproj:NAME=VALUE", the envmap as "worldproj:envmap=...". */
wp_status wp__hdr_add_tags(const wp_meta *meta, const unsigned char *in, size_t n,
                           unsigned char **out, size_t *out_len, wp_error *err)
{
    *out = NULL;
    *out_len = 0;
    /* The header's end: the first empty line. */
    size_t end = 0;
    while (end + 1 < n && !(in[end] == '\n' && in[end + 1] == '\n'))
        end++;
    if (end + 1 >= n)
        return wp_error_set(err, WP_ERR_INTERNAL, "a Radiance header without its end");
    end++; /* just after the last header line's newline */
    buf b = {0};
    put(&b, (const char *)in, end);
    const char *e = wp_meta_get(meta, "envmap");
    if (e) {
        puts_(&b, "worldproj:envmap=");
        puts_(&b, e);
        puts_(&b, "\n");
    }
    for (int i = 0; i < meta->count; i++) {
        const wp_attr *a = &meta->attr[i];
        if (strncmp(a->name, "worldproj:", 10) != 0 || !xml_name(a->name + 10) ||
            strcmp(a->name, "worldproj:envmap") == 0)
            continue;
        puts_(&b, a->name);
        puts_(&b, "=");
        for (const char *v = a->value; *v; v++)
            put(&b, (unsigned char)*v < 0x20 ? " " : v, 1);
        puts_(&b, "\n");
    }
    put(&b, (const char *)in + end, n - end);
    if (b.failed) {
        free(b.p);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    }
    *out = (unsigned char *)b.p;
    *out_len = b.n;
    return WP_OK;
}

wp_status wp__hdr_read_tags(const unsigned char *d, size_t n, wp_meta *meta, wp_error *err)
{
    (void)err;
    size_t i = 0;
    if (n > 65536)
        n = 65536; /* a header is a few lines */
    while (i < n) {
        const unsigned char *nl = memchr(d + i, '\n', n - i);
        size_t len = nl ? (size_t)(nl - (d + i)) : n - i;
        if (len == 0 || !nl)
            break; /* the header's end */
        const char *line = (const char *)d + i;
        const char *eq = memchr(line, '=', len);
        if (len > 10 && eq && strncmp(line, "worldproj:", 10) == 0) {
            size_t kl = (size_t)(eq - line), vl = len - kl - 1;
            char key[WP_META_NAME_SIZE], value[WP_META_VALUE_SIZE];
            if (kl < sizeof key && vl < sizeof value && !memchr(line, '\0', len)) {
                memcpy(key, line, kl);
                key[kl] = '\0';
                memcpy(value, eq + 1, vl);
                value[vl] = '\0';
                wp_error ignored; /* one that does not fit is skipped */
                if (strcmp(key, "worldproj:envmap") != 0) {
                    if (xml_name(key + 10))
                        (void)wp_meta_set(meta, key, value, &ignored);
                } else if (!strcmp(value, "latlong") || !strcmp(value, "cube")) {
                    (void)wp_meta_set(meta, "envmap", value, &ignored);
                }
            }
        }
        i += len + 1;
    }
    return WP_OK;
}
