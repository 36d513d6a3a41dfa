"""Every option that more than one command takes, declared once.

As in rasterio's ``rio/options.py``: a command is a stack of ``@options.x_opt``
lines plus its own few.  An option that a configuration key can set names the
key (``config_key``); ``roorient.cli.settings.resolve`` then applies flag >
environment > config file > user config > the input file > default, for every
command alike.  Flag values are checked by the coercer of their key
(``roorient.cli.config.KEYS``), so a flag, a ``ROORIENT_*`` variable and a line
of ``roorient.yaml`` obey one rule.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import click

from roorient.units import ANGLE_UNITS

FORMATS = ("auto", "table", "json", "jsonl", "csv")
PICTURE_FORMATS = ("png", "svg")
PAPER_NS = ("6", "12", "20", "42", "110")

Decorator = Callable[[Callable[..., Any]], Callable[..., Any]]


class SharedOption(click.Option):
    """An option declared in this module; ``config_key`` is the key that can set it."""

    def __init__(self, *args: Any, config_key: str | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.config_key = config_key


class Checked(click.ParamType):
    """A flag value checked by ``coercer`` (which raises ValueError)."""

    def __init__(self, coercer: Callable[[Any], Any], expected: str, name: str = "float"):
        self.coercer = coercer
        self.expected = expected
        self.name = name

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if not isinstance(value, str):
            return value
        try:
            return self.coercer(value)
        except (ValueError, TypeError):
            from roorient.errors import shown

            self.fail(f"{shown(value)}; expected {self.expected}", param, ctx)


class Length(Checked):
    """A positive length up to the readers' limit for coordinates (``config.length``): a
    --focal or --bx of 1e308 is refused here, not met as parallel rays (issue 21, M3)."""

    def __init__(self) -> None:
        from roorient.cli.config import length, max_length

        super().__init__(length, f"a positive length up to {max_length():g}")


class Setting(Checked):
    """A flag value checked by the coercer of its configuration key, as a config value is."""

    def __init__(self, key: str, name: str = "float") -> None:
        from roorient.cli.config import KEYS

        self.key = key
        super().__init__(*KEYS[key], name=name)


#: a parametric layout's lengths (b, k, z): the closed forms hold z**2 and k**4
MIN_LAYOUT_LENGTH = 1e-12


def _layout_length(value: Any) -> float:
    from roorient.cli.config import length

    f = length(value)
    if f < MIN_LAYOUT_LENGTH:
        raise ValueError("too small")
    return f


def _extent(value: Any) -> float:
    from roorient.cli.config import max_length

    f = float(value)
    if not 0 <= f <= max_length():
        raise ValueError("out of range")
    return f


LAYOUT_LENGTH = Checked(_layout_length, "a length between 1e-12 and 1e12")
EXTENT = Checked(_extent, "a length between 0 and 1e12")


def _option(*decls: str, config_key: str | None = None, **kwargs: Any) -> Decorator:
    if config_key is not None:
        kwargs["help"] = f"{kwargs['help']} [config: {config_key}]"
    return click.option(*decls, cls=SharedOption, config_key=config_key, **kwargs)


def parse_centre(text: str) -> str | tuple[float, float, float]:
    """'diagonal', 'base' or X,Y,Z (as checked by the ``centre`` key) -> the centre spec."""
    t = text.strip().lower()
    if t in ("diagonal", "base"):
        return t
    parts = text.split(",")
    if len(parts) == 3:
        try:
            x, y, z = (float(p) for p in parts)
            return (x, y, z)
        except ValueError:
            pass
    raise click.BadParameter(f"{text!r}; expected 'diagonal', 'base' or X,Y,Z",
                             param_hint="--centre")


def parse_grid(text: str | None) -> tuple[int, int] | None:
    """NX,NY (or NXxNY) -> (nx, ny)."""
    if text is None:
        return None
    parts = text.replace("x", ",").split(",")
    try:
        nx, ny = (int(p) for p in parts)
    except ValueError:
        raise click.BadParameter(f"{text!r}; expected NX,NY such as 9,9",
                                 param_hint="--grid") from None
    if nx < 2 or ny < 2 or nx * ny > 1_000_000:
        raise click.BadParameter(f"{text!r}; expected 2 <= NX, NY and NX*NY <= 1e6",
                                 param_hint="--grid")
    return nx, ny


def _grid_callback(ctx: click.Context, param: click.Parameter, value: Any) -> Any:
    return parse_grid(value)


# ------------------------------------------------------------ the model


base_opt = _option(
    "--base", type=Setting("base"), default=None, config_key="base",
    help="Base b (overrides the file's '# base:').")
elements_opt = _option(
    "--elements", type=click.Choice(("dependent", "independent")), default=None,
    help="The elements solved for: dependent (default; db_y, db_z, dκ, dφ, dω of the right "
    "projector) or independent (κ′, φ′ of the left, κ″, φ″, ω″ of the right; the base "
    "fixed; docs/conventions.md).")
height_opt = _option(
    "--height", type=Setting("height"), default=None, config_key="height",
    help="Model height z for points without a z column (flat terrain); with --block: the "
    "flying height above the ground, m (instead of --scale).")
centre_opt = _option(
    "--centre", "centre", type=Setting("centre", "text"), default=None, config_key="centre",
    help="Rotation centre: diagonal (default), base, or X,Y,Z.")

# ------------------------------------------------------- the adjustment

sigma0_opt = _option(
    "--sigma0", type=Setting("sigma0"), default=None, config_key="sigma0",
    help="A priori standard deviation of unit weight: the std of the elements then use "
    "it, not m0 (design needs it to give the std).")
sigma_image_opt = _option(
    "--sigma-image", "sigma_image", type=Setting("sigma_image"), default=None,
    config_key="sigma_image",
    help="Std of every image coordinate (image unit, e.g. 0.005 mm), as a sigma column: "
    "each criterion derives its observations' std from it (the y-parallax's is about "
    "sqrt(2) S); --sigma0 then defaults to 1 (docs/orient.md#weights).")
method_opt = _option(
    "--method", type=click.Choice(["auto", "qr", "cholesky"]), default=None,
    config_key="method",
    help="Solver for the column-scaled system: auto (default: Cholesky where the scaled "
    "condition number is <= 1e6, else QR), qr or cholesky.")
alpha_opt = _option(
    "--alpha", type=Setting("alpha"), default=None, config_key="alpha",
    help="Significance level of the global chi-square test (default 0.05).")
alpha0_opt = _option(
    "--alpha0", type=Setting("alpha0"), default=None, config_key="alpha0",
    help="Significance level of the single-observation w/tau tests and of the MDB "
    "(default 0.001).")
beta_opt = _option(
    "--beta", type=Setting("beta"), default=None, config_key="beta",
    help="Power for the minimal detectable bias (default 0.80; delta0 = 4.13).")
snoop_opt = _option(
    "--snoop/--no-snoop", default=None, config_key="snoop",
    help="Iterative data snooping: remove the worst observation over critical, adjust "
    "again, until none is (f is kept >= 2).")
robust_opt = _option(
    "--robust", type=click.Choice(["huber", "danish", "igg3", "none"]), default=None,
    config_key="robust",
    help="Robust IRLS weight function (none: plain least squares); final statistics from "
    "an ordinary adjustment of the accepted observations.")
criterion_opt = _option(
    "--criterion", type=click.Choice(["parallax", "coplanarity", "collinearity"]),
    default="parallax", show_default=True,
    help="Estimation criterion: parallax (Jochmann's eq. (1) iterated on the model "
    "y-parallaxes), coplanarity (least squares on det[B; r_L; M_R^T r_R] = 0, the "
    "textbook method) or collinearity (a bundle with the model points as unknowns).")

# ------------------------------------------------------------- output

residuals_opt = _option(
    "--residuals/--no-residuals", default=None, config_key="residuals",
    help="--no-residuals: lean records, without residuals, points and matrices.")
effects_opt = _option(
    "--effects/--no-effects", default=None, config_key="effects",
    help="Records: add each residual's MDB effect on the five elements, about the centre "
    "and base-centred (10 numbers a residual; every record has the one-number external "
    "reliability).")
verbose_opt = _option(
    "--verbose", "-v", "verbose", is_flag=True, default=False,
    help="Table: add the elements about the centre, the correlation matrix, the test "
    "settings, t, blunder, MDB and its effects, and the cofactors.")
angle_unit_opt = _option(
    "--angle-unit", type=Setting("angle_unit", "UNIT"), default=None,
    config_key="angle_unit", help=f"Unit of the angles in the output: {', '.join(ANGLE_UNITS)} "
    "or an alias (deg/degrees, grad = gon, radians, ...); default rad.")
format_opt = _option(
    "--format", "fmt", type=click.Choice(FORMATS), default=None, config_key="format",
    help="auto: a table on a terminal, JSON Lines otherwise (or from the -o extension).")
picture_format_opt = _option(
    "--format", "picture_format", type=click.Choice(PICTURE_FORMATS), default="png",
    show_default=True, help="Picture format of --per-model (with -o the extension decides).")
output_opt = _option(
    "-o", "--output", type=click.Path(dir_okay=False), default=None,
    help="Write to FILE (atomically, and only on exit 0; on exit 1 to FILE.partial); "
    "default and '-': stdout. A picture's extension (.png, .svg) decides its format.")
config_opt = _option(
    "--config", "config_path", type=click.Path(dir_okay=False), default=None,
    help="YAML config file (default ./roorient.yaml), read over the user config "
    "($XDG_CONFIG_HOME/roorient/config.yaml). An option marked [config: KEY] takes KEY from "
    "there and ROORIENT_KEY from the environment; the flag wins.")

# ------------------------------------------------------------- layouts

layout_opt = _option(
    "--layout", type=click.Choice(PAPER_NS), default=None,
    help="The paper's layout of N points (section 2) instead of a FILE (design and "
    "simulate default to 20).")
case_opt = _option(
    "--case", type=click.Choice(["A", "M", "a", "m"]), default="M", show_default=True,
    help="Case A (areas shrunk to their corners) or M (section 2.7) of --layout.")
b_opt = _option("--b", "b", type=LAYOUT_LENGTH, default=90.0, show_default=True,
                help="Base b of a parametric layout (model units).")
k_opt = _option("--k", "k", type=LAYOUT_LENGTH, default=80.0, show_default=True,
                help="Half-width k of a parametric layout: the outer points are at y = +-k.")
z_opt = _option("--z", "z", type=LAYOUT_LENGTH, default=None,
                help="Model height z of a parametric layout (flat terrain; default 152).")
d_opt = _option("--d", "d", type=EXTENT, default=None, help="Area extent d in y.")
e_opt = _option("--e", "e", type=EXTENT, default=None, help="Area extent e in x.")
d_prime_opt = _option("--d-prime", type=EXTENT, default=None,
                      help="Spacing d' in y (default d).")
e_prime_opt = _option("--e-prime", type=EXTENT, default=None,
                      help="Spacing e' in x (default e).")
grid_opt = _option("--grid", default=None, metavar="NX,NY", callback=_grid_callback,
                   help="A regular NX,NY grid over x in [0, b], y in [-k, k].")
def check_unit(ctx: click.Context, param: click.Parameter, value: str | None) -> str | None:
    """A unit label is a short printable word: it is written into files (``# unit: mm``),
    so a newline or another control character in it could add a metadata line."""
    if value is not None and (not value.isprintable() or not value.strip()
                              or len(value) > 32 or "," in value or "#" in value):
        from roorient.cli.output import printable

        raise click.BadParameter(f"'{printable(value)[:40]}'; expected a short unit label "
                                 "such as mm, m or px (printable, no comma or '#')")
    return value


unit_opt = _option("--unit", default="mm", show_default=True, callback=check_unit,
                   help="Length unit label of a parametric layout.")


def layout_options(command: Any) -> Any:
    """The options that choose a layout (a FILE's base and height, or a paper or
    parametric layout), in the order --help lists them: design and simulate."""
    for opt in reversed((layout_opt, case_opt, b_opt, k_opt, z_opt, d_opt, e_opt,
                         d_prime_opt, e_prime_opt, grid_opt, base_opt, height_opt,
                         unit_opt)):
        command = opt(command)
    return command

# ------------------------------------------------------------- the raw chain

camera_opt = _option(
    "--camera", "camera", type=click.Path(dir_okay=False), default=None,
    help="Camera file (YAML): focal, principal point, calibrated fiducials, distortion, "
    "refraction (docs/interior.md).")
marks_opt = _option(
    "--marks", "marks", type=click.Path(dir_okay=False), default=None,
    help="Measured fiducial marks (CSV photo,fiducial,x,y): each photo first goes through "
    "its interior orientation.")
transform_opt = _option(
    "--transform", type=click.Choice(["similarity", "affine", "projective"]),
    default="affine", show_default=True,
    help="Interior-orientation transform from the measured marks to the fiducial system.")
mark_sigma_opt = _option(
    "--mark-sigma", type=Checked(lambda v: _positive_float(v), "a positive number"),
    default=None,
    help="Std of each measured mark coordinate (marks units): with the camera's "
    "fiducial_sigma, weights the interior orientation (default: unweighted, s0 in mm).")


def _positive_float(value: Any) -> float:
    f = float(value)
    if not (f > 0 and f < float("inf")):
        raise ValueError("not positive")
    return f


# ------------------------------------------------------------- ground control
control_opt = _option(
    "--control", "control", type=click.Path(dir_okay=False), default=None,
    help="CSV of ground control: point, X, Y, Z and optionally sx, sy, sz (std) and role "
    "(control, check, horizontal, vertical); '-' reads stdin.  With --block also a pattern: "
    "perimeter:I[,height-chains:J], corners or none (default perimeter:4).")
control_axes_opt = _option(
    "--control-axes", "control_axes", type=click.Choice(("ENU", "NEU"), case_sensitive=False),
    default=None, help="Axes of the control file: ENU (X east, Y north, Z up; the default) "
    "or NEU (a survey system with X north, Y east); overrides its '# axes:' line.")
absolute_angles_opt = _option(
    "--angles", "angles", type=click.Choice(("object-to-model", "model-to-object")),
    default="object-to-model", show_default=True,
    help="Convention of the absolute orientation's angles: object-to-model (Wolf & Dewitt, "
    "Kraus, 3DCONF: M = R3(κ)R2(φ)R1(ω), r_m ~ M (r_o - t), R = Mᵀ) or model-to-object "
    "(Lichti: r_o = λ R r_m + t with R = R3(κ)R2(φ)R1(ω)).")


# ------------------------------------------------------------- image pairs and strips

focal_opt = _option(
    "--focal", "-c", "focal", type=Length(), default=None,
    help="Principal distance c, in the unit of the image coordinates "
    "(overrides the file's '# focal:').")
bx_opt = _option(
    "--bx", "bx", type=Length(), default=None,
    help="Base component bx, the model's scale (default: the mean x-parallax "
    "mean(x1 - x2) of the (first) pair; overrides the file's '# bx:').")


# ------------------------------------------------------------- planning a block
def _in(lo: float, hi: float) -> Callable[[Any], float]:
    def coerce(value: Any) -> float:
        if not lo <= float(value) < hi:
            raise ValueError("out of range")
        return float(value)
    return coerce


def parse_block(text: str) -> tuple[int, int]:
    """STRIPSxPHOTOS: 1..99 strips of 2..99 photos (the photo ids have two digits each)."""
    a, sep, b = text.lower().partition("x")
    if not sep or not (1 <= int(a) <= 99 and 2 <= int(b) <= 99):
        raise ValueError("out of range")
    return int(a), int(b)


POSITIVE = Checked(_positive_float, "a positive number")
FRACTION = Checked(_in(0.0, 1.0), "a fraction in [0, 1)")
block_opt = _option("--block", type=Checked(parse_block, "STRIPSxPHOTOS, e.g. 4x10 (1..99 "
                                            "strips of 2..99 photos)", "text"),
                    default=None, metavar="SxP",
                    help="Plan a block of S strips of P photos (docs/design.md#planning-a-block).")
format_size_opt = _option("--format-size", type=POSITIVE, default=230.0, show_default=True,
                          help="With --block: the square image format, mm.")
scale_opt = _option("--photo-scale", "scale", type=POSITIVE, default=None,
                    help="With --block: the photo scale 1:M (default 10000; or --height).")
overlap_opt = _option("--overlap", type=FRACTION, default=0.6, show_default=True, help="With "
                      "--block: the forward overlap.")
sidelap_opt = _option("--sidelap", type=FRACTION, default=0.3, show_default=True, help="With "
                      "--block: the side overlap.")
points_per_model_opt = _option(
    "--points-per-model", type=click.Choice(["6", "9", "12", "20"]), default="6",
    show_default=True, help="With --block: the layout of every model (6: von Gruber).")
cross_strips_opt = _option("--cross-strips", is_flag=True, help="With --block: two more "
                           "strips flown across its ends.")
sigma_control_opt = _option("--sigma-control", type=POSITIVE, default=0.01, show_default=True,
                            help="With --block: the std of each control coordinate, m.")
centres_sigma_opt = _option("--sigma-centres", "centres_sigma", type=POSITIVE, default=None,
                            help="With --block: GNSS camera centres with this std, m.")
relief_opt = _option("--relief", type=float, default=0.0, show_default=True,
                     help="Terrain relief: z varies by up to +-RELIEF (layout unit; with "
                     "--block: m, Z = RELIEF sin(X/700) cos(Y/900)).")


def block_options(command: Any) -> Any:
    """A planned block (design and simulate --block); --height is the flying height (m),
    --control a pattern or a control CSV, --relief (relief_opt) in m."""
    for opt in reversed((block_opt, focal_opt, format_size_opt, scale_opt, overlap_opt,
                         sidelap_opt, points_per_model_opt, cross_strips_opt, control_opt,
                         sigma_control_opt, centres_sigma_opt, sigma_image_opt)):
        command = opt(command)
    return command
