/* color.cpp — colour conversion through OpenColorIO.
 *
 * A wp_color holds one OpenColorIO configuration: the caller's file, $OCIO,
 * or the small one written out below as YAML. Colour space names are looked
 * up the way OpenColorIO does (case-insensitively, roles and aliases
 * included), and "linear", "Linear" and "scene_linear" — the names
 * OpenImageIO gives float files — always mean the configuration's
 * scene_linear role, so that a file's reported space works with any
 * configuration.
 *
 * Converting an image runs a CPU processor over it a row at a time. The
 * colour channels are those other than alpha: three or more of them, the
 * first three are converted as RGB and any further ones are left as they
 * are (they are not colour in any sense the configuration knows); one or
 * two of them, each is converted as a grey (R = G = B) and takes the
 * result's first channel. Colour in memory is associated with alpha, so it
 * is divided by a positive alpha before conversion and multiplied by it
 * after; alpha itself is never changed. Data spaces ("raw", isdata) are
 * never converted: an image in one stays as it is, and converting to one
 * only relabels it.
 */
#include "wp_color.h"

#include <OpenColorIO/OpenColorIO.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <exception>
#include <locale>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <strings.h>
#include <sys/stat.h>

namespace OCIO = OCIO_NAMESPACE;

struct wp_color {
    OCIO::ConstConfigRcPtr config;
    std::string linear_name;
    std::string source; /* file name, for messages */
};

namespace {

/* The built-in configuration. The reference is scene-linear with Rec.709
 * primaries; each other space says how to get to it (decode). sRGB's
 * piecewise curve is OpenColorIO's ExponentWithLinearTransform with
 * gamma 2.4 and offset 0.055, BT.709's the same shape with 1/0.45 and
 * 0.099; forward is the decoding direction. OpenColorIO derives the linear
 * segment from the power segment so that they join smoothly, which for
 * BT.709 means a slope of 4.514 where the standard rounds to 4.5 (under
 * 6e-5 apart, near black only). */
const char builtin_config[] = R"(ocio_profile_version: 2

search_path: ""
strictparsing: true
luma: [0.2126, 0.7152, 0.0722]

roles:
  default: raw
  reference: linear
  scene_linear: linear
  data: raw
  color_picking: sRGB
  texture_paint: sRGB
  matte_paint: sRGB

file_rules:
  - !<Rule> {name: Default, colorspace: default}

displays:
  sRGB:
    - !<View> {name: sRGB, colorspace: sRGB}
    - !<View> {name: Raw, colorspace: raw}

active_displays: []
active_views: []

colorspaces:
  - !<ColorSpace>
    name: linear
    family: ""
    description: scene-linear light, Rec.709 primaries (the working space)
    bitdepth: 32f
    isdata: false
    allocation: lg2
    allocationvars: [-15, 6]

  - !<ColorSpace>
    name: sRGB
    family: ""
    description: the sRGB transfer function (IEC 61966-2-1), Rec.709 primaries
    bitdepth: 32f
    isdata: false
    allocation: uniform
    to_scene_reference: !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055, direction: forward}

  - !<ColorSpace>
    name: rec709
    family: ""
    description: the BT.709 camera transfer function (OETF), Rec.709 primaries
    bitdepth: 32f
    isdata: false
    allocation: uniform
    to_scene_reference: !<ExponentWithLinearTransform> {gamma: 2.2222222222222222, offset: 0.099, direction: forward}

  - !<ColorSpace>
    name: gamma22
    family: ""
    description: a pure 2.2 power function, Rec.709 primaries
    bitdepth: 32f
    isdata: false
    allocation: uniform
    to_scene_reference: !<ExponentTransform> {value: [2.2, 2.2, 2.2, 1], direction: forward}

  - !<ColorSpace>
    name: raw
    family: ""
    description: data, never converted
    bitdepth: 32f
    isdata: true
    allocation: uniform
)";

const char builtin_name[] = "built-in colour configuration";

std::string one_line(std::string s)
{
    for (char &ch : s)
        if (ch == '\n')
            ch = ' ';
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    return s;
}

bool is_linear_alias(const char *name)
{
    return strcasecmp(name, "linear") == 0 ||
           strcasecmp(name, "scene_linear") == 0;
}

/* The exponent of a gamma colour space's name as files declare them
 * (PNG's gAMA read as "Gamma2.2", OpenImageIO's "GammaCorrected1.8" from a
 * Radiance GAMMA= line), or 0. The number has a decimal point or is one
 * digit, so that the built-in "gamma22" is not read as 22. */
double gamma_of(const char *name)
{
    static const char *const prefixes[] = {"GammaCorrected", "Gamma"};
    for (const char *p : prefixes) {
        size_t n = std::strlen(p);
        if (strncasecmp(name, p, n) != 0)
            continue;
        const char *v = name + n;
        std::istringstream is(v);
        is.imbue(std::locale::classic());
        double g = 0;
        if (!(is >> g) || !is.eof() || !(g > 0) || !std::isfinite(g) ||
            (!std::strchr(v, '.') && std::strlen(v) != 1))
            return 0;
        return g;
    }
    return 0;
}

/* The configuration's colour space for a name, or NULL. */
OCIO::ConstColorSpaceRcPtr lookup(const wp_color *c, const char *name)
{
    if (is_linear_alias(name))
        return c->config->getColorSpace(c->linear_name.c_str());
    return c->config->getColorSpace(name);
}

/* The exponent of a gamma space that a file declares and the
 * configuration does not name, else 0. Such a space is v^gamma in the
 * configuration's scene-linear space (so with its primaries), for any
 * exponent. */
double declared_gamma(const wp_color *c, const char *name)
{
    return lookup(c, name) ? 0 : gamma_of(name);
}

bool known(const wp_color *c, const char *name)
{
    return lookup(c, name) || gamma_of(name);
}

bool is_data(const wp_color *c, const char *name)
{
    OCIO::ConstColorSpaceRcPtr cs = lookup(c, name);
    return cs && cs->isData();
}

/* v^g (decoding: forward), or its inverse. */
OCIO::ExponentTransformRcPtr power(double g, OCIO::TransformDirection dir)
{
    OCIO::ExponentTransformRcPtr t = OCIO::ExponentTransform::Create();
    const double value[4] = {g, g, g, 1};
    t->setValue(value);
    t->setNegativeStyle(OCIO::NEGATIVE_CLAMP);
    t->setDirection(dir);
    return t;
}

/* from → to through scene-linear, where either is a declared gamma. */
OCIO::ConstProcessorRcPtr gamma_processor(const wp_color *c, const char *from, const char *to)
{
    OCIO::GroupTransformRcPtr g = OCIO::GroupTransform::Create();
    const char *lin = c->linear_name.c_str();
    double gf = declared_gamma(c, from), gt = declared_gamma(c, to);
    if (gf)
        g->appendTransform(power(gf, OCIO::TRANSFORM_DIR_FORWARD));
    const char *a = gf ? lin : lookup(c, from)->getName();
    const char *b = gt ? lin : lookup(c, to)->getName();
    if (std::strcmp(a, b) != 0) {
        OCIO::ColorSpaceTransformRcPtr cst = OCIO::ColorSpaceTransform::Create();
        cst->setSrc(a);
        cst->setDst(b);
        g->appendTransform(cst);
    }
    if (gt)
        g->appendTransform(power(gt, OCIO::TRANSFORM_DIR_INVERSE));
    return c->config->getProcessor(g);
}

wp_status create(wp_color **out, const char *config_path, wp_error *err)
{
    const char *path = config_path;
    if (!path) {
        const char *env = std::getenv("OCIO");
        if (env && *env)
            path = env;
    }
    std::unique_ptr<wp_color> c(new wp_color);
    try {
        if (path) {
            struct stat st;
            if (::stat(path, &st) != 0) {
                int e = errno;
                return wp_error_set(err, WP_ERR_CONFIG, "%s: %s", path,
                                    std::strerror(e));
            }
            c->source = path;
            c->config = OCIO::Config::CreateFromFile(path);
        } else {
            c->source = builtin_name;
            std::istringstream is(builtin_config);
            c->config = OCIO::Config::CreateFromStream(is);
        }
        c->config->validate();
    } catch (const OCIO::Exception &e) {
        wp_status s = wp_error_set(err, WP_ERR_CONFIG, "%s: %s",
                                   c->source.c_str(),
                                   one_line(e.what()).c_str());
        return s;
    }
    OCIO::ConstColorSpaceRcPtr lin =
        c->config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
    if (!lin)
        lin = c->config->getColorSpace(OCIO::ROLE_REFERENCE);
    if (!lin) {
        wp_status s = wp_error_set(err, WP_ERR_CONFIG,
                                   "%s: no scene_linear role",
                                   c->source.c_str());
        return s;
    }
    c->linear_name = lin->getName();
    *out = c.release();
    return WP_OK;
}

/* Channels to convert, and how: rgb = the first three of `idx` as RGB,
 * else each of `idx` as a grey. */
struct channel_plan {
    std::vector<int> idx;
    bool rgb;
};

channel_plan plan_channels(const wp_image *img)
{
    channel_plan p;
    for (int ch = 0; ch < img->channels; ch++)
        if (ch != img->alpha)
            p.idx.push_back(ch);
    p.rgb = p.idx.size() >= 3;
    if (p.rgb)
        p.idx.resize(3);
    return p;
}

/* Decoding an 8- or 16-bit file gives only 256 or 65536 values per
 * channel, so its conversion is a table of the processor's results for
 * those values (powf for sRGB was a tenth of a conversion's time). The
 * table holds what the processor gives for the grey (v, v, v), channel by
 * channel; it stands for RGB conversions only when the processor has no
 * crosstalk between channels, and always for greys. A row with any sample
 * that is not a code value (premultiplied alpha divides them), within the
 * rounding of code / max · max in float, goes through the processor as
 * before. */
struct code_table {
    float scale = 0; /* code values: v × scale is an integer; 0: no table */
    std::vector<float> lut; /* 3 per code */
};

code_table make_table(const OCIO::ConstProcessorRcPtr &proc,
                      const OCIO::ConstCPUProcessorRcPtr &cpu, const wp_image *img,
                      bool rgb)
{
    code_table t;
    int codes = img->type == WP_TYPE_UINT8 ? 256 : img->type == WP_TYPE_UINT16 ? 65536 : 0;
    if (!codes || (rgb && proc->hasChannelCrosstalk()) ||
        (size_t)img->width * (size_t)img->height < (size_t)codes * 4)
        return t;
    t.scale = (float)(codes - 1);
    t.lut.resize((size_t)codes * 3);
    for (int i = 0; i < codes; i++)
        for (int c = 0; c < 3; c++)
            t.lut[(size_t)i * 3 + (size_t)c] = (float)i / t.scale;
    OCIO::PackedImageDesc desc(t.lut.data(), (long)codes, 1, 3);
    cpu->apply(desc);
    return t;
}

/* Converts n RGB triples in place from the table; false (nothing changed)
 * when one is not a code value. */
bool from_table(const code_table &t, float *rgb, size_t n, bool grey)
{
    if (!t.scale)
        return false;
    size_t codes = t.lut.size() / 3;
    for (size_t j = 0; j < n * 3; j += grey ? 3 : 1) {
        float v = rgb[j] * t.scale, r = std::nearbyint(v);
        /* code × (1/65535) × 65535 is off by up to 0.008 near the top */
        if (!(r >= 0.0f && (size_t)r < codes && std::fabs(v - r) <= 1e-3f + r * 2.4e-7f))
            return false;
    }
    for (size_t j = 0; j < n * 3; j++) {
        if (grey && j % 3)
            continue;
        size_t code = (size_t)std::nearbyint(rgb[j] * t.scale);
        rgb[j] = t.lut[code * 3 + (grey ? 0 : j % 3)];
    }
    return true;
}

/* Any other value (a rendered image, to be encoded for its file) goes
 * through a table of the processor's results at 1024 points per octave
 * over [2^-24, 2^12), read with linear interpolation between neighbours:
 * within an octave the points are evenly spaced, so the float's exponent
 * and top ten mantissa bits are the index and the other thirteen the
 * fraction. For sRGB's curve that is within 1e-6 of the processor (its
 * kink at the toe is the worst place), far below a 16-bit code; powf per
 * sample was a quarter of an 8-bit output's conversion time. Used under
 * the same no-crosstalk rule as the code table; a row with a value outside
 * the range (negative, tiny, huge, NaN) goes through the processor; +0 has
 * its own entry. */
struct curve_table {
    bool ok = false;
    std::vector<float> lut; /* 3 per point */
    std::vector<float> pair; /* per point and channel: lut, next point's lut − lut */
    float zero[3] = {0, 0, 0}; /* the processor's value for +0 */
};

constexpr int curve_lo = 127 - 24, curve_hi = 127 + 12; /* biased exponents */
constexpr unsigned curve_points = (unsigned)(curve_hi - curve_lo) * 1024u + 1u;

static inline uint32_t float_bits(float v)
{
    uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
}

curve_table make_curve(const OCIO::ConstProcessorRcPtr &proc,
                       const OCIO::ConstCPUProcessorRcPtr &cpu, const wp_image *img,
                       bool rgb)
{
    curve_table t;
    if ((rgb && proc->hasChannelCrosstalk()) ||
        (size_t)img->width * (size_t)img->height < (size_t)curve_points * 4)
        return t;
    t.lut.resize((size_t)curve_points * 3);
    for (unsigned i = 0; i < curve_points; i++) {
        uint32_t b = ((uint32_t)curve_lo << 23) + (i << 13);
        float v;
        std::memcpy(&v, &b, sizeof v);
        for (int c = 0; c < 3; c++)
            t.lut[(size_t)i * 3 + (size_t)c] = v;
    }
    OCIO::PackedImageDesc desc(t.lut.data(), (long)curve_points, 1, 3);
    cpu->apply(desc);
    t.pair.resize(t.lut.size() * 2);
    for (size_t k = 0; k < t.lut.size(); k++) {
        t.pair[2 * k] = t.lut[k];
        t.pair[2 * k + 1] = k + 3 < t.lut.size() ? t.lut[k + 3] - t.lut[k] : 0.0f;
    }
    OCIO::PackedImageDesc zdesc(t.zero, 1, 1, 3);
    cpu->apply(zdesc);
    t.ok = true;
    return t;
}

bool from_curve(const curve_table &t, float *rgb, size_t n, bool grey)
{
    if (!t.ok)
        return false;
    const uint32_t lo = (uint32_t)curve_lo << 23, hi = (uint32_t)curve_hi << 23;
    uint32_t bad = 0; /* not returned at the first: the loop vectorises */
    size_t step = grey ? 3 : 1;
    for (size_t j = 0; j < n * 3; j += step) {
        uint32_t b;
        std::memcpy(&b, rgb + j, sizeof b); /* negatives and NaNs are ≥ hi */
        bad |= (uint32_t)(b - lo >= hi - lo) & (uint32_t)(b != 0);
    }
    if (bad)
        return false;
    if (!grey) {
        /* the same arithmetic as below, from the pairs */
        const float *pair = t.pair.data();
        for (size_t i = 0; i < n; i++)
            for (size_t c = 0; c < 3; c++) {
                float *v = rgb + 3 * i + c;
                uint32_t bits = float_bits(*v);
                uint32_t b = bits - lo;
                const float *e = pair + ((size_t)(b >> 13) * 3 + c) * 2;
                float f = (float)(b & 0x1fffu) * (1.0f / 8192.0f);
                *v = bits ? e[0] + f * e[1] : t.zero[c];
            }
        return true;
    }
    for (size_t j = 0; j < n * 3; j++) {
        if (grey && j % 3)
            continue;
        uint32_t bits = float_bits(rgb[j]);
        if (bits == 0) {
            rgb[j] = t.zero[grey ? 0 : j % 3];
            continue;
        }
        uint32_t b = bits - lo;
        size_t k = (size_t)(b >> 13) * 3 + (grey ? 0 : j % 3);
        float f = (float)(b & 0x1fffu) * (1.0f / 8192.0f);
        rgb[j] = t.lut[k] + f * (t.lut[k + 3] - t.lut[k]);
    }
    return true;
}

/* Rows y0 … y1−1 of img converted (the tables built already). */
void convert_rows(const OCIO::ConstCPUProcessorRcPtr &cpu, const code_table &table,
                  const curve_table &curve, const channel_plan &plan, wp_image *img, int y0,
                  int y1)
{
    size_t w = (size_t)img->width;
    std::vector<float> rgb(w * 3);
    size_t passes = plan.rgb ? 1 : plan.idx.size();
    /* Packed RGB without alpha (rendered frames): the row is converted in
     * place, by the same tables, without the copies. */
    bool packed = plan.rgb && img->alpha < 0 && img->channels == 3 && plan.idx[0] == 0 &&
                  plan.idx[1] == 1 && plan.idx[2] == 2;
    for (int y = y0; packed && y < y1; y++) {
        float *row = wp_image_pixel(img, 0, y);
        if (!from_table(table, row, w, false) && !from_curve(curve, row, w, false)) {
            OCIO::PackedImageDesc desc(row, (long)w, 1, 3);
            cpu->apply(desc);
        }
    }
    for (int y = y0; !packed && y < y1; y++) {
        for (size_t pass = 0; pass < passes; pass++) {
            for (size_t x = 0; x < w; x++) {
                const float *px = wp_image_pixel(img, (int)x, y);
                float a = img->alpha >= 0 ? px[img->alpha] : 1.0f;
                float k = a > 0.0f ? 1.0f / a : 1.0f;
                for (int i = 0; i < 3; i++)
                    rgb[x * 3 + (size_t)i] =
                        px[plan.idx[plan.rgb ? (size_t)i : pass]] * k;
            }
            if (!from_table(table, rgb.data(), w, !plan.rgb) &&
                !from_curve(curve, rgb.data(), w, !plan.rgb)) {
                OCIO::PackedImageDesc desc(rgb.data(), (long)w, 1, 3);
                cpu->apply(desc);
            }
            for (size_t x = 0; x < w; x++) {
                float *px = wp_image_pixel(img, (int)x, y);
                float a = img->alpha >= 0 ? px[img->alpha] : 1.0f;
                float k = a > 0.0f ? a : 1.0f;
                if (plan.rgb)
                    for (int i = 0; i < 3; i++)
                        px[plan.idx[(size_t)i]] = rgb[x * 3 + (size_t)i] * k;
                else
                    px[plan.idx[pass]] = rgb[x * 3] * k;
            }
        }
    }
}

/* Threads for a conversion: `threads` (0: one per core), fewer for a
 * small image, at least 2^16 samples (and 8 rows) each. */
int thread_count(int threads, const wp_image *img)
{
    if (threads <= 0) {
        unsigned n = std::thread::hardware_concurrency();
        threads = n > 0 ? (int)n : 1;
    }
    size_t samples = (size_t)img->width * (size_t)img->height * (size_t)img->channels;
    size_t by_size = (samples >> 16) + 1;
    int by_rows = img->height / 8 > 0 ? img->height / 8 : 1;
    if ((size_t)threads > by_size)
        threads = (int)by_size;
    if (threads > by_rows)
        threads = by_rows;
    return threads < 1 ? 1 : threads > 64 ? 64 : threads;
}

/* Every row is converted the same way whatever band it falls in (the
 * tables are shared and read only; OpenColorIO's CPU processors may be
 * applied from several threads at once), so the result does not depend on
 * the thread count. A thread that cannot start leaves its band to this
 * one. */
void convert_pixels(const OCIO::ConstProcessorRcPtr &proc, wp_image *img, int threads)
{
    channel_plan plan = plan_channels(img);
    if (plan.idx.empty())
        return;
    OCIO::ConstCPUProcessorRcPtr cpu = proc->getDefaultCPUProcessor();
    code_table table = make_table(proc, cpu, img, plan.rgb);
    curve_table curve = make_curve(proc, cpu, img, plan.rgb);
    int nt = thread_count(threads, img);
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> failed((size_t)nt);
    std::vector<int> left;
    for (int i = 1; i < nt; i++) {
        int y0 = (int)((long long)img->height * i / nt);
        int y1 = (int)((long long)img->height * (i + 1) / nt);
        try {
            pool.emplace_back([&, i, y0, y1] {
                try {
                    convert_rows(cpu, table, curve, plan, img, y0, y1);
                } catch (...) {
                    failed[(size_t)i] = std::current_exception();
                }
            });
        } catch (const std::system_error &) {
            left.push_back(i);
        }
    }
    try {
        convert_rows(cpu, table, curve, plan, img, 0, (int)((long long)img->height / nt));
        for (int i : left)
            convert_rows(cpu, table, curve, plan, img, (int)((long long)img->height * i / nt),
                         (int)((long long)img->height * (i + 1) / nt));
    } catch (...) {
        failed[0] = std::current_exception();
    }
    for (std::thread &t : pool)
        t.join();
    for (const std::exception_ptr &e : failed)
        if (e)
            std::rethrow_exception(e);
}

void set_space(wp_image *img, const char *to)
{
    std::snprintf(img->colorspace, sizeof img->colorspace, "%s", to);
}

/* The processor from one space to another, or null when the conversion
 * changes no value (the same space, data on either side). */
OCIO::ConstProcessorRcPtr processor(const wp_color *c, const char *from, const char *to,
                                    wp_error *err, wp_status *s)
{
    *s = WP_OK;
    if (strcasecmp(from, to) == 0)
        return nullptr;
    for (const char *name : {from, to})
        if (!known(c, name)) {
            *s = wp_error_set(err, WP_ERR_CONFIG, "unknown colour space '%s'", name);
            return nullptr;
        }
    if (is_data(c, from) || is_data(c, to))
        return nullptr;
    if (declared_gamma(c, from) || declared_gamma(c, to))
        return gamma_processor(c, from, to);
    OCIO::ConstColorSpaceRcPtr src = lookup(c, from), dst = lookup(c, to);
    if (src->isData() || dst->isData() || std::strcmp(src->getName(), dst->getName()) == 0)
        return nullptr;
    return c->config->getProcessor(src, dst);
}

wp_status convert(const wp_color *c, wp_image *img, const char *to, int threads,
                  wp_error *err)
{
    if (std::strlen(to) >= sizeof img->colorspace)
        return wp_error_set(err, WP_ERR_CONFIG,
                            "colour space name '%s' is too long", to);
    wp_status s;
    OCIO::ConstProcessorRcPtr proc = processor(c, img->colorspace, to, err, &s);
    if (s != WP_OK)
        return s;
    if (!proc) {
        if (strcasecmp(img->colorspace, to) != 0 && is_data(c, img->colorspace))
            return WP_OK; /* data stays data, and says so */
        set_space(img, to);
        return WP_OK;
    }
    convert_pixels(proc, img, threads);
    set_space(img, to);
    return WP_OK;
}

} // namespace

extern "C" {

wp_status wp_color_create(wp_color **out, const char *config_path,
                          wp_error *err)
{
    *out = nullptr;
    try {
        return create(out, config_path, err);
    } catch (const std::bad_alloc &) {
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    } catch (const std::exception &e) {
        return wp_error_set(err, WP_ERR_INTERNAL, "%s", e.what());
    } catch (...) {
        return wp_error_set(err, WP_ERR_INTERNAL,
                            "unknown exception loading a colour configuration");
    }
}

void wp_color_destroy(wp_color *c)
{
    delete c;
}

const char *wp_color_linear_name(const wp_color *c)
{
    return c->linear_name.c_str();
}

wp_status wp_color_check(const wp_color *c, const char *space, wp_error *err)
{
    try {
        if (!known(c, space))
            return wp_error_set(err, WP_ERR_CONFIG,
                                "unknown colour space '%s'", space);
        return WP_OK;
    } catch (const std::exception &e) {
        return wp_error_set(err, WP_ERR_CONFIG, "%s: %s", c->source.c_str(),
                            one_line(e.what()).c_str());
    } catch (...) {
        return wp_error_set(err, WP_ERR_INTERNAL, "unknown exception");
    }
}

bool wp_color_code_table(const wp_color *c, const wp_image *img, const char *from,
                         const char *to, float *table)
{
    try {
        wp_status s;
        OCIO::ConstProcessorRcPtr proc = processor(c, from, to, nullptr, &s);
        channel_plan plan = plan_channels(img);
        if (!proc || img->alpha >= 0 || plan.idx.empty())
            return false;
        code_table t = make_table(proc, proc->getDefaultCPUProcessor(), img, plan.rgb);
        if (!t.scale)
            return false;
        std::memcpy(table, t.lut.data(), t.lut.size() * sizeof(float));
        return true;
    } catch (...) {
        return false;
    }
}

wp_status wp_color_convert(const wp_color *c, wp_image *img, const char *to,
                           wp_error *err)
{
    return wp_color_convert_threads(c, img, to, 0, err);
}

wp_status wp_color_convert_threads(const wp_color *c, wp_image *img, const char *to,
                                   int threads, wp_error *err)
{
    try {
        return convert(c, img, to, threads, err);
    } catch (const OCIO::Exception &e) {
        return wp_error_set(err, WP_ERR_CONFIG, "%s: %s to %s: %s",
                            c->source.c_str(), img->colorspace, to,
                            one_line(e.what()).c_str());
    } catch (const std::bad_alloc &) {
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    } catch (const std::exception &e) {
        return wp_error_set(err, WP_ERR_INTERNAL, "%s", e.what());
    } catch (...) {
        return wp_error_set(err, WP_ERR_INTERNAL, "unknown exception");
    }
}

} // extern "C"
