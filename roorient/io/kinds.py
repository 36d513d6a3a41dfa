"""The file kinds of the table reader (``roorient.io.table``), declared as data.

Each kind names its columns, their aliases (lower case, ``_`` for a space) and their
checks.  A header cell may add a unit, ``x [mm]`` or ``x (mm)`` (``roorient.io.header``):
coordinates must be in the file's unit; a ``convert`` column (py, a std) may be in
another length unit and is converted.  The readers of ``roorient.io.parallax``,
``roorient.io.images`` and ``roorient.io.layout``
read their files with these; ``docs/`` lists the aliases.
"""

from __future__ import annotations

from roorient.io.table import Column, Kind

POINT = Column("point", ("pt", "id", "name", "point_id"), numeric=False)
SIGMA_PY = Column("sigma", ("std", "sd", "sigma_py"), positive="expected a positive number",
                  convert=True)
WEIGHT = Column("weight", ("w",), positive="expected a positive number", length=False)
MODEL = Column("model", ("model_id", "pair"), numeric=False)
BASE = Column("base", ("b",), constant=True)
PY = Column("py", ("p_y", "pary", "parallax", "y_parallax"), required=True, convert=True)

#: parallax files (``roorient adjust``): one or many models of y-parallaxes
PARALLAX = Kind(
    name="parallax",
    columns=(
        POINT,
        Column("x", required=True),
        Column("y", required=True),
        Column("z"),  # optional when a height is given
        PY,
        SIGMA_PY,
        WEIGHT,
        MODEL,
        BASE,
    ),
    example="point,x,y,z,py",
    expected="expected at least x, y, py (and z unless a height is given)",
    rows="rows of parallaxes",
    group="model",
    point="point",
    exclusive=("sigma", "weight"),
    repeatable=("x", "y", "z"),  # repeated readings of py at one place (the paper's case A)
)

#: layout files (``roorient design FILE``): planned points; a parallax file is a layout too
LAYOUT = Kind(
    name="layout",
    columns=(
        POINT,
        Column("x", required=True),
        Column("y", required=True),
        Column("z", positive="expected z > 0 (z points to the nadir)"),
        *(Column(c.name, c.aliases, c.numeric, read=False)
          for c in (PY, SIGMA_PY, WEIGHT, MODEL, BASE)),
    ),
    example="point,x,y,z",
    expected="expected point,x,y,z",
    rows="points",
    point="point",
    repeatable=("x", "y", "z"),  # a point planned to be read more than once
)

#: image-coordinate files (``roorient orient``): one stereo pair
IMAGE_PAIR = Kind(
    name="image pair",
    columns=(
        POINT,
        Column("x1", ("xl", "x'", "x_1", "x_left", "xleft"), required=True),
        Column("y1", ("yl", "y'", "y_1", "y_left", "yleft"), required=True),
        Column("x2", ("xr", "x''", "x_2", "x_right", "xright"), required=True),
        Column("y2", ("yr", "y''", "y_2", "y_right", "yright"), required=True),
        Column("sigma", ("std", "sd"), positive="expected a positive number", convert=True),
    ),
    example="point,x1,y1,x2,y2",
    expected="expected point, x1, y1, x2, y2 (or xl, yl, xr, yr) and optionally sigma",
    rows="rows of image coordinates",
    point="point",
)

PHOTO = Column("photo", ("image", "photo_id", "image_id", "frame"), numeric=False, required=True)

#: fiducial-mark files (``roorient interior``, ``--marks``): the marks as measured, by photo
MARKS = Kind(
    name="marks",
    columns=(
        PHOTO,
        Column("fiducial", ("fid", "mark", "fiducial_id"), numeric=False, required=True),
        Column("x", ("u", "col", "column", "px_x"), required=True),
        Column("y", ("v", "row", "px_y"), required=True),
    ),
    example="photo,fiducial,x,y",
    expected="expected photo, fiducial, x, y (the marks as measured)",
    rows="rows of measured fiducial marks",
    group="photo",
    point="fiducial",
    any_order=True,  # row order is no information: a photo's rows are gathered
)

#: image observations in long form (``roorient refine``, ``orient``, ``strip``): one row per
#: point of a photo, optionally with the std of each image coordinate
OBSERVATIONS = Kind(
    name="observations",
    columns=(
        PHOTO,
        POINT,
        Column("x", ("u", "col", "column", "px_x"), required=True),
        Column("y", ("v", "row", "px_y"), required=True),
        Column("sigma", ("std", "sd"), positive="expected a positive number", convert=True),
    ),
    example="photo,point,x,y",
    expected="expected photo, point, x, y and optionally sigma (one row per measured image "
             "point, in any order)",
    rows="rows of image observations",
    group="photo",
    point="point",
    any_order=True,  # rows by photo or by point alike: a photo's rows are gathered
)

#: object-space points: ground control (``roorient absolute --control``, ``strip --control``)
#: with optional sigmas and a role (control, check, horizontal, vertical)
CONTROL = Kind(
    name="control points",
    columns=(
        POINT,
        Column("X", ("x", "e", "east", "easting"), required=True, blank=True),
        Column("Y", ("y", "n", "north", "northing"), required=True, blank=True),
        Column("Z", ("z", "h", "height", "elevation"), required=True, blank=True),
        Column("sx", ("sigma_x", "std_x", "sdx"), positive="expected a positive number",
               convert=True),
        Column("sy", ("sigma_y", "std_y", "sdy"), positive="expected a positive number",
               convert=True),
        Column("sz", ("sigma_z", "std_z", "sdz", "sh"), positive="expected a positive number",
               convert=True),
        Column("role", ("type", "use", "kind"), numeric=False),
    ),
    example="point,X,Y,Z",
    expected="expected point, X, Y, Z and optionally sx, sy, sz, role",
    rows="control points",
    point="point",
)

#: model points (``roorient absolute MODEL.csv``): coordinates in the model system
MODEL_POINTS = Kind(
    name="model points",
    columns=(
        POINT,
        Column("X", ("x",), required=True),
        Column("Y", ("y",), required=True),
        Column("Z", ("z",), required=True),
    ),
    example="point,X,Y,Z",
    expected="expected point, X, Y, Z",
    rows="model points",
    point="point",
)

#: exterior orientations (``roorient bundle --approx``): one row per photo, the centre in
#: the object unit and the angles of M = R3(kappa) R2(phi) R1(omega) in radians
# X, Y, Z of a projection centre (object units), shared by the exterior orientations
# and the measured camera centres.
CENTRE_XYZ = (
    Column("X", ("x", "xc", "x0"), required=True),
    Column("Y", ("y", "yc", "y0"), required=True),
    Column("Z", ("z", "zc", "z0"), required=True),
)

EXTERIOR = Kind(
    name="exterior orientations",
    columns=(
        PHOTO,
        *CENTRE_XYZ,
        Column("omega", ("om", "w"), required=True, length=False),
        Column("phi", ("ph", "p"), required=True, length=False),
        Column("kappa", ("ka", "k"), required=True, length=False),
    ),
    example="photo,X,Y,Z,omega,phi,kappa",
    expected="expected photo, X, Y, Z, omega, phi, kappa (angles in radians)",
    rows="rows of exterior orientations",
    point="photo",
)

#: measured camera centres (``roorient bundle --centres``, GNSS): with their std
CENTRES = Kind(
    name="camera centres",
    columns=(
        PHOTO,
        *CENTRE_XYZ,
        Column("sx", ("sigma_x", "std_x", "sdx"), required=True,
               positive="expected a positive number", convert=True),
        Column("sy", ("sigma_y", "std_y", "sdy"), required=True,
               positive="expected a positive number", convert=True),
        Column("sz", ("sigma_z", "std_z", "sdz"), required=True,
               positive="expected a positive number", convert=True),
    ),
    example="photo,X,Y,Z,sx,sy,sz",
    expected="expected photo, X, Y, Z, sx, sy, sz",
    rows="rows of camera centres",
    point="photo",
)
