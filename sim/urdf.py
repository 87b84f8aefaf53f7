"""Small URDF writers: robots are generated from their parameters, never shipped as files."""


def inertial(mass, ixx, iyy, izz, origin=(0, 0, 0)):
    x, y, z = origin
    return (f'<inertial><origin xyz="{x!r} {y!r} {z!r}"/><mass value="{mass!r}"/>'
            f'<inertia ixx="{ixx!r}" iyy="{iyy!r}" izz="{izz!r}" ixy="0" ixz="0" iyz="0"/></inertial>')


def geometry_box(sx, sy, sz):
    return f'<geometry><box size="{sx!r} {sy!r} {sz!r}"/></geometry>'


def geometry_cylinder(radius, length):
    return f'<geometry><cylinder radius="{radius!r}" length="{length!r}"/></geometry>'


def geometry_sphere(radius):
    return f'<geometry><sphere radius="{radius!r}"/></geometry>'


def material(rgba):
    return '<material name="c{}"><color rgba="{}"/></material>'.format(
        abs(hash(rgba)) % 10**6, " ".join(repr(float(c)) for c in rgba))


def origin(xyz=(0, 0, 0), rpy=(0, 0, 0)):
    return '<origin xyz="{} {} {}" rpy="{} {} {}"/>'.format(*(repr(float(v)) for v in (*xyz, *rpy)))
