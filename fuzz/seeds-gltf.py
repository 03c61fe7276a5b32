#!/usr/bin/env python3
"""Writes the seed inputs of the `gltf` fuzz target into fuzz/corpus/gltf/: small valid
glTF files that reach every part of glint's reader (GLB and JSON containers, external
layouts, node hierarchies, strips and fans, materials and their extensions, embedded
images, cameras, punctual lights). Run from the repository root; libFuzzer grows the
corpus from them."""
import base64, json, os, struct, zlib

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "gltf")


def png(w, h, rgba):
    """A tiny RGBA PNG, written by hand so the script needs nothing installed."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    rows = b"".join(b"\0" + bytes(rgba[y * w * 4:(y + 1) * w * 4]) for y in range(h))
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


class Buffer:
    """One binary buffer with its bufferViews and accessors appended to `doc`."""
    def __init__(self, doc):
        self.doc, self.data = doc, bytearray()
        doc.setdefault("bufferViews", [])
        doc.setdefault("accessors", [])

    def view(self, data):
        while len(self.data) % 4:
            self.data.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(data)})
        self.data += data
        return len(self.doc["bufferViews"]) - 1

    def floats(self, rows, kind):
        flat = [x for r in rows for x in r]
        acc = {"bufferView": self.view(struct.pack(f"<{len(flat)}f", *flat)), "componentType": 5126,
               "count": len(rows), "type": kind}
        if kind == "VEC3":
            acc["min"] = [min(r[i] for r in rows) for i in range(3)]
            acc["max"] = [max(r[i] for r in rows) for i in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def indices(self, idx):
        self.doc["accessors"].append({"bufferView": self.view(struct.pack(f"<{len(idx)}H", *idx)),
                                      "componentType": 5123, "count": len(idx), "type": "SCALAR"})
        return len(self.doc["accessors"]) - 1


def glb(doc, bin_data):
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    bin_data = bytes(bin_data) + b"\0" * (-len(bin_data) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_data), 0x004E4942) + bin_data
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def triangle():
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
           "nodes": [{"mesh": 0, "translation": [0, 0, -3]}],
           "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1],
                                                    "metallicFactor": 0, "roughnessFactor": 0.5}}]}
    b = Buffer(doc)
    pos = b.floats([(-1, -1, 0), (1, -1, 0), (0, 1, 0)], "VEC3")
    nrm = b.floats([(0, 0, 1)] * 3, "VEC3")
    doc["meshes"] = [{"primitives": [{"attributes": {"POSITION": pos, "NORMAL": nrm},
                                      "indices": b.indices([0, 1, 2]), "material": 0}]}]
    doc["buffers"] = [{"byteLength": len(b.data)}]
    return glb(doc, b.data)


def hierarchy():
    """JSON with an embedded buffer: nested transforms, a strip and a fan, a camera,
    the three punctual lights, emission and transmission."""
    doc = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0, 3]}],
           "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength",
                              "KHR_materials_transmission", "KHR_materials_ior"],
           "nodes": [{"children": [1], "rotation": [0, 0.3826834, 0, 0.9238795], "scale": [2, 1, 1]},
                     {"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.5, 0, -4, 1],
                      "children": [2]},
                     {"extensions": {"KHR_lights_punctual": {"light": 1}}, "translation": [0, 3, 0]},
                     {"camera": 0, "translation": [0, 0.5, 2]}],
           "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.01, "aspectRatio": 1.5}}],
           "extensions": {"KHR_lights_punctual": {"lights": [
               {"type": "point", "intensity": 20, "color": [1, 0.9, 0.8]},
               {"type": "spot", "intensity": 40, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
               {"type": "directional", "intensity": 2}]}},
           "materials": [
               {"emissiveFactor": [1, 0.5, 0.2], "doubleSided": True,
                "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 3}}},
               {"pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 0},
                "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1},
                               "KHR_materials_ior": {"ior": 1.45}}}]}
    b = Buffer(doc)
    strip = b.floats([(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0.2), (0, 2, 0)], "VEC3")
    fan = b.floats([(0, 0, -1), (1, 0, -1), (1, 1, -1), (0, 1.2, -1), (-1, 0.5, -1)], "VEC3")
    doc["meshes"] = [{"primitives": [{"attributes": {"POSITION": strip}, "mode": 5, "material": 0},
                                     {"attributes": {"POSITION": fan}, "mode": 6, "material": 1}]}]
    doc["buffers"] = [{"byteLength": len(b.data),
                       "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(b.data)).decode()}]
    return json.dumps(doc, indent=1).encode()


def textured():
    """A quad with uvs, a base colour texture from the binary chunk, a normal texture
    (tangents generated), a texture transform, and an alpha mask."""
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
           "extensionsUsed": ["KHR_texture_transform"],
           "nodes": [{"mesh": 0}],
           "samplers": [{"magFilter": 9728, "minFilter": 9987, "wrapS": 33071, "wrapT": 33648}],
           "materials": [{"alphaMode": "MASK", "alphaCutoff": 0.4,
                          "pbrMetallicRoughness": {"baseColorTexture": {
                              "index": 0, "extensions": {"KHR_texture_transform": {
                                  "offset": [0.1, 0.2], "rotation": 0.3, "scale": [2, 2]}}},
                              "metallicRoughnessTexture": {"index": 0}},
                          "normalTexture": {"index": 1, "scale": 0.7}}]}
    b = Buffer(doc)
    colour = png(2, 2, [255, 0, 0, 255, 0, 255, 0, 90, 0, 0, 255, 255, 255, 255, 255, 20])
    normal = png(2, 2, [128, 128, 255, 255, 160, 128, 230, 255, 128, 100, 240, 255, 128, 128, 255, 255])
    doc["images"] = [{"bufferView": b.view(colour), "mimeType": "image/png"},
                     {"bufferView": b.view(normal), "mimeType": "image/png"}]
    doc["textures"] = [{"source": 0, "sampler": 0}, {"source": 1}]
    pos = b.floats([(-1, -1, -2), (1, -1, -2), (1, 1, -2), (-1, 1, -2)], "VEC3")
    uv = b.floats([(0, 1), (1, 1), (1, 0), (0, 0)], "VEC2")
    doc["meshes"] = [{"primitives": [{"attributes": {"POSITION": pos, "TEXCOORD_0": uv},
                                      "indices": b.indices([0, 1, 2, 0, 2, 3]), "material": 0}]}]
    doc["buffers"] = [{"byteLength": len(b.data)}]
    return glb(doc, b.data)


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    for name, data in [("seed-triangle.glb", triangle()), ("seed-hierarchy.gltf", hierarchy()),
                       ("seed-textured.glb", textured())]:
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
        print(f"{name}: {len(data)} bytes")
