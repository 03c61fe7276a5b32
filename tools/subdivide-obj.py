#!/usr/bin/env python3
"""Midpoint (1-to-4) subdivision of an OBJ's triangles, LEVELS times: the million-triangle
benchmark mesh of issue 8 without committing it (the bunny's 69,451 triangles, twice,
give 1,111,216).

    python3 tools/subdivide-obj.py ../shared/data/meshes/bunny.obj /tmp/bunny1m.obj 2

Only `v` and `f` records are read (faces are fanned from their first corner); every new
vertex is the midpoint of its edge, shared by the two triangles beside it, so the surface
keeps the original's shape and the mesh stays closed where the original is.
"""
import sys


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    src, dst, levels = sys.argv[1], sys.argv[2], int(sys.argv[3])
    verts, tris = [], []
    with open(src) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == 'v':
                verts.append(tuple(map(float, parts[1:4])))
            elif parts[0] == 'f':
                idx = [int(p.split('/')[0]) for p in parts[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                tris += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
    for _ in range(levels):
        mid = {}

        def m(a, b):
            key = (a, b) if a < b else (b, a)
            if key not in mid:
                pa, pb = verts[a], verts[b]
                verts.append(tuple((x + y) / 2 for x, y in zip(pa, pb)))
                mid[key] = len(verts) - 1
            return mid[key]

        new = []
        for a, b, c in tris:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            new += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        tris = new
    with open(dst, 'w') as f:
        f.write('# %s subdivided %d times (1-to-4 midpoint), for benchmarks only\n' % (src, levels))
        for v in verts:
            f.write('v %.7g %.7g %.7g\n' % v)
        for a, b, c in tris:
            f.write('f %d %d %d\n' % (a + 1, b + 1, c + 1))
    print('%d vertices, %d triangles' % (len(verts), len(tris)))


if __name__ == '__main__':
    main()
