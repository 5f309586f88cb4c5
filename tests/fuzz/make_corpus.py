#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets (tests/fuzz/corpus/<target>/): small valid files
of every feature each reader knows, made here or by `unscatter` itself, never taken from
../shared. Run by hand after a reader learns a feature; the output is committed.

    python3 tests/fuzz/make_corpus.py build/bin/unscatter
"""
import base64
import io
import json
import pathlib
import shutil
import struct
import subprocess
import sys
import tempfile
import zipfile
import zlib

ROOT = pathlib.Path(__file__).resolve().parent
CORPUS = ROOT / "corpus"


def png(width, height, rows, colour_type=2, bit_depth=8):
    """A PNG of raw scanlines `rows` (bytes per row, without the filter byte)."""
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


RGB_2X2 = png(2, 2, [bytes([255, 0, 0, 0, 255, 0]), bytes([0, 0, 255, 255, 255, 255])])


def box(size=(4.0, 3.0, 2.0)):
    """A box as 6 quads of 4 corners, with a texture coordinate and a colour per corner."""
    sx, sy, sz = size
    faces = [[(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)], [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
             [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)], [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],
             [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)], [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)]]
    corners = []
    for f, face in enumerate(faces):
        for k, (x, y, z) in enumerate(face):
            corners.append(((x * sx, y * sy, z * sz), (0.125 + 0.25 * (k % 2), 0.25 + 0.5 * (k // 2)),
                            (0.25 * (f % 4), 0.5, 1.0 - 0.125 * f)))
    quads = [[4 * f + k for k in range(4)] for f in range(6)]
    return corners, quads


def write(target, name, data):
    folder = CORPUS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def obj_corpus(unscatter, scratch):
    subprocess.run([unscatter, "demo-model", "--out", str(scratch / "demo")], check=True,
                   stdout=subprocess.DEVNULL)
    demo = (scratch / "demo" / "demo.obj").read_text().replace("mtllib demo.mtl", "mtllib fuzz.mtl")
    mtl = (scratch / "demo" / "demo.mtl").read_text().replace("demo_texture.png", "t.png")
    write("obj", "demo_textured.obj", demo + "\n#@mtl\n" + mtl)
    corners, quads = box()
    text = "mtllib fuzz.mtl\no box\ng sides\nusemtl paint\n"
    text += "".join("v %g %g %g %g %g %g\n" % (*p, *c) for p, _, c in corners)
    text += "".join("vt %g %g\n" % uv for _, uv, _ in corners)
    text += "vn 0 0 1\n"
    text += "".join("f " + " ".join("%d/%d/1" % (i + 1, i + 1) for i in q) + "\n" for q in quads)
    write("obj", "box_colours_quads.obj", text + "\n#@mtl\nnewmtl paint\nKd 0.8 0.5 0.2\nmap_Kd t.png\n")
    write("obj", "negative_indices.obj",
          "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf -4 -2 -3\nf -4 -3 -1\nf -4 -1 -2\nf -3 -2 -1\n")
    write("obj", "no_mtl.obj", "mtllib missing.mtl\nusemtl none\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")


def gltf_corpus(unscatter, scratch):
    # The charts' descriptions at full size (every feature); the slab's model cropped to 2 mm
    # (the sphere's 65 k triangles are too big a seed).
    for kind in ("slab", "sphere"):
        out = scratch / (kind + ".glb")
        subprocess.run([unscatter, "chart", kind, "--out", str(out)], check=True,
                       stdout=subprocess.DEVNULL)
        write("chart_json", kind + ".chart.json", (scratch / (kind + ".chart.json")).read_bytes())
    out = scratch / "small_slab.glb"
    subprocess.run([unscatter, "chart", "slab", "--out", str(out), "--extent-mm", "2",
                    "--thickness-mm", "1"], check=True, stdout=subprocess.DEVNULL)
    write("gltf", "slab.glb", out.read_bytes())
    # A tetrahedron in JSON glTF with an embedded buffer, vertex colours, texture coordinates,
    # a sampler and an embedded PNG texture.
    positions = [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1]
    uvs = [0, 0, 1, 0, 0, 1, 1, 1]
    colours = [1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1]
    indices = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]
    blob = (struct.pack("<12f", *positions) + struct.pack("<8f", *uvs) +
            struct.pack("<12f", *colours) + struct.pack("<12H", *indices))
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [0, 0, 0], "scale": [0.01, 0.01, 0.01]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "COLOR_0": 2},
                                    "indices": 3, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0.9, 0.8, 1],
                                                "baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"wrapS": 33071, "wrapT": 33648}],
        "images": [{"uri": "data:image/png;base64," + base64.b64encode(RGB_2X2).decode()}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                        {"buffer": 0, "byteOffset": 80, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 128, "byteLength": 24}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 3, "componentType": 5123, "count": 12, "type": "SCALAR"}],
    }
    write("gltf", "tetra_embedded.gltf", json.dumps(doc, indent=1))


def ply_corpus():
    corners, quads = box()
    head = ("ply\nformat {fmt} 1.0\ncomment TextureFile t.png\nelement vertex 24\nproperty float x\n"
            "property float y\nproperty float z\nproperty float s\nproperty float t\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 6\n"
            "property list uchar int vertex_indices\nend_header\n")
    ascii_body = "".join("%g %g %g %g %g %d %d %d\n" % (*p, *uv, *(round(255 * v) for v in c))
                         for p, uv, c in corners)
    ascii_body += "".join("4 %d %d %d %d\n" % tuple(q) for q in quads)
    write("ply", "box_ascii.ply", head.format(fmt="ascii") + ascii_body)
    for fmt, order in (("binary_little_endian", "<"), ("binary_big_endian", ">")):
        body = b"".join(struct.pack(order + "5f3B", *p, *uv, *(round(255 * v) for v in c))
                        for p, uv, c in corners)
        body += b"".join(struct.pack(order + "B4i", 4, *q) for q in quads)
        write("ply", "box_%s.ply" % fmt, head.format(fmt=fmt).encode() + body)
    # Normals, 16-bit colours and MeshLab's per-corner texcoord lists.
    text = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
            "property double z\nproperty float nx\nproperty float ny\nproperty float nz\n"
            "property ushort red\nproperty ushort green\nproperty ushort blue\nelement face 4\n"
            "property list uchar uint vertex_indices\nproperty list uchar float texcoord\n"
            "element extra 1\nproperty int ignored\nend_header\n"
            "0 0 0 0 0 1 65535 0 0\n1 0 0 0 0 1 0 65535 0\n0 1 0 0 0 1 0 0 65535\n"
            "0 0 1 0 0 1 1000 2000 3000\n"
            "3 0 2 1 6 0 0 0 1 1 0\n3 0 1 3 6 0 0 1 0 1 1\n3 0 3 2 6 0 0 1 1 0 1\n"
            "3 1 2 3 6 0 0 1 0 0 1\n7\n")
    write("ply", "normals_ushort_corner_uvs.ply", text)


CONTENT_TYPES = ('<?xml version="1.0" encoding="UTF-8"?><Types xmlns="http://schemas.openxmlformats.org/'
                 'package/2006/content-types"><Default Extension="rels" ContentType="application/'
                 'vnd.openxmlformats-package.relationships+xml"/><Default Extension="model" '
                 'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>'
                 '<Default Extension="png" ContentType="image/png"/></Types>')
RELS = ('<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats.org/'
        'package/2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="rel0" '
        'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
TEXTURE_RELS = ('<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats.org/'
                'package/2006/relationships"><Relationship Target="/3D/Textures/t.png" Id="rel1" '
                'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dtexture"/></Relationships>')
TETRA = ('<mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="4" y="0" z="0"/><vertex x="0" y="4" z="0"/>'
         '<vertex x="0" y="0" z="4"/></vertices><triangles>{t}</triangles></mesh>')


def package(resources, build, unit="millimeter", texture=False):
    model = ('<?xml version="1.0" encoding="UTF-8"?><model unit="%s" xmlns="http://schemas.microsoft.com/'
             '3dmanufacturing/core/2015/02" xmlns:m="http://schemas.microsoft.com/3dmanufacturing/material/'
             '2015/02"><resources>%s</resources><build>%s</build></model>' % (unit, resources, build))
    out = io.BytesIO()
    entries = [("[Content_Types].xml", CONTENT_TYPES), ("_rels/.rels", RELS), ("3D/3dmodel.model", model)]
    if texture:
        entries += [("3D/_rels/3dmodel.model.rels", TEXTURE_RELS), ("3D/Textures/t.png", RGB_2X2)]
    with zipfile.ZipFile(out, "w") as z:
        for name, data in entries:
            # A fixed time stamp, so that the corpus is the same bytes every time it is made.
            z.writestr(zipfile.ZipInfo(name, date_time=(2026, 1, 1, 0, 0, 0)), data,
                       compress_type=zipfile.ZIP_DEFLATED)
    return out.getvalue()


def threemf_corpus():
    plain = ('<triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/>'
             '<triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/>')
    write("3mf", "tetra.3mf", package('<object id="1" type="model">' + TETRA.format(t=plain) + "</object>",
                                      '<item objectid="1"/>'))
    coloured = ('<triangle v1="0" v2="2" v3="1" pid="2" p1="0" p2="1" p3="2"/>'
                '<triangle v1="0" v2="1" v3="3" pid="1" p1="0"/><triangle v1="0" v2="3" v3="2"/>'
                '<triangle v1="1" v2="2" v3="3" pid="2" p1="1"/>')
    write("3mf", "colours_base_materials.3mf", package(
        '<basematerials id="1"><base name="red" displaycolor="#C80A14"/><base name="blue" '
        'displaycolor="#0000FFFF"/></basematerials><m:colorgroup id="2"><m:color color="#FF0000"/>'
        '<m:color color="#00FF00"/><m:color color="#0000FF"/></m:colorgroup>'
        '<object id="3" type="model" pid="1" pindex="1">' + TETRA.format(t=coloured) + "</object>",
        '<item objectid="3" transform="0 1 0 -1 0 0 0 0 1 10 20 30"/>', unit="centimeter"))
    textured = ('<triangle v1="0" v2="2" v3="1" pid="6" p1="0" p2="1" p3="2"/>'
                '<triangle v1="0" v2="1" v3="3" pid="6" p1="0" p2="1" p3="3"/>'
                '<triangle v1="0" v2="3" v3="2" pid="6" p1="0" p2="3" p3="2"/>'
                '<triangle v1="1" v2="2" v3="3" pid="6" p1="1" p2="2" p3="3"/>')
    write("3mf", "textured.3mf", package(
        '<m:texture2d id="5" path="/3D/Textures/t.png" contenttype="image/png" tilestyleu="mirror" '
        'tilestylev="clamp"/><m:texture2dgroup id="6" texid="5"><m:tex2coord u="0" v="0"/>'
        '<m:tex2coord u="1" v="0"/><m:tex2coord u="0" v="1"/><m:tex2coord u="1" v="1"/></m:texture2dgroup>'
        '<object id="1" type="model" pid="6" pindex="0">' + TETRA.format(t=textured) + "</object>",
        '<item objectid="1"/>', texture=True))
    write("3mf", "components.3mf", package(
        '<object id="1" type="model">' + TETRA.format(t=plain) + '</object><object id="2" type="model">'
        '<components><component objectid="1"/><component objectid="1" transform="1 0 0 0 1 0 0 0 1 10 0 0"/>'
        '</components></object><object id="3" type="support">' + TETRA.format(t=plain) + "</object>",
        '<item objectid="2"/><item objectid="2" transform="1 0 0 0 1 0 0 0 1 0 0 100"/><item objectid="3"/>'))


def vrml_corpus():
    write("vrml", "textured_box.wrl", """#VRML V2.0 utf8
# A textured box: Transform, DEF/USE, ImageTexture with repeat flags, texCoordIndex.
DEF Box Transform { translation 0 0 0 rotation 0 1 0 0.5 scale 0.01 0.01 0.01 children [
  Shape {
    appearance Appearance { material Material { diffuseColor 0.8 0.7 0.6 }
      texture ImageTexture { url [ "missing.png" "t.png" ] repeatS FALSE repeatT TRUE } }
    geometry IndexedFaceSet {
      coord DEF P Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 1, 1 0 1, 1 1 1, 0 1 1 ] }
      texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1, 0 1 ] }
      coordIndex [ 0 3 2 1 -1, 4 5 6 7 -1, 0 1 5 4 -1, 1 2 6 5 -1, 2 3 7 6 -1, 3 0 4 7 -1 ]
      texCoordIndex [ 0 1 2 3 -1, 0 1 2 3 -1, 0 1 2 3 -1, 0 1 2 3 -1, 0 1 2 3 -1, 0 1 2 3 -1 ]
    }
  }
] }
Transform { translation 0.02 0 0 children USE Box }
""")
    write("vrml", "colours_switch_lod.wrl", """#VRML V2.0 utf8
PROTO Unused [ field SFFloat x 1 eventIn SFBool go ] { Group { } }
Switch { whichChoice 1 choice [ Box { } Shape {
  geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0, 0 0 1 ] }
    color Color { color [ 1 0 0, 0 1 0, 0 0 1, 1 1 1 ] }
    colorIndex [ 0 1 2 -1 0 1 3 -1 0 3 2 -1 1 2 3 -1 ]
    coordIndex [ 0 2 1 -1 0 1 3 -1 0 3 2 -1 1 2 3 -1 ]
    ccw FALSE solid TRUE creaseAngle 0.5
  } } ] }
LOD { range [ 10 ] level [ Shape {
  appearance Appearance { material Material { diffuseColor 0.2 0.4 0.6 } }
  geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 9, 4 0 9, 4 4 9, 2 1 9, 0 4 9 ] }
    color Color { color [ 0.5 0.5 0.5 ] } colorPerVertex FALSE convex FALSE
    coordIndex [ 0 1 2 3 4 ] } } Shape { geometry Sphere { } } ] }
DEF S Script { field SFInt32 n 0x1F eventOut SFTime t url "javascript: function f() {}" }
ROUTE S.t TO X.y
""")


def texture_corpus(scratch):
    write("texture", "rgb.png", RGB_2X2)
    write("texture", "grey.png", png(2, 1, [bytes([0, 200])], colour_type=0))
    write("texture", "grey_alpha.png", png(1, 2, [bytes([10, 255]), bytes([200, 0])], colour_type=4))
    write("texture", "rgba16.png", png(1, 1, [struct.pack(">4H", 65535, 1000, 0, 32768)], colour_type=6,
                                       bit_depth=16))
    (scratch / "rgb.png").write_bytes(RGB_2X2)
    if shutil.which("oiiotool"):
        subprocess.run(["oiiotool", str(scratch / "rgb.png"), "-o", str(scratch / "rgb.jpg")], check=True)
        write("texture", "rgb.jpg", (scratch / "rgb.jpg").read_bytes())


def profile_corpus():
    source = ROOT.parent.parent / "driver" / "profiles"
    for name in ("polyjet-base.json", "j750.json"):
        write("profile_json", name, (source / name).read_bytes())
    # A self-inheriting profile (the loader must name the cycle).
    write("profile_json", "self_inherits.json", '{"inherits": "fuzz", "name": "fuzz"}')


def measured_patches_corpus():
    # Measurement exports: Lab D50 with names and quotes, 8-bit sRGB with tabs and an extra
    # column, semicolons with the columns out of order.
    write("measured_patches", "lab.csv", "SAMPLE_ID,SAMPLE_NAME,LAB_L,LAB_A,LAB_B\n"
          "1,white,93.12,-0.41,2.05\n2,\"cyan 100%\",48.80,-31.22,-46.10\n")
    write("measured_patches", "rgb_tabs.csv",
          "# export\npatch\tRGB_R\tRGB_G\tRGB_B\tXYZ_X\n3\t255\t0\t128\t1\n4\t0\t0\t0\t2\n")
    write("measured_patches", "semicolons.csv",
          "SAMPLE_NAME;LAB_B;SAMPLE_ID;LAB_L;LAB_A\n\"a \"\"quoted\"\" name\";0;1;100;0\n")


def main():
    unscatter = sys.argv[1] if len(sys.argv) > 1 else "build/bin/unscatter"
    shutil.rmtree(CORPUS, ignore_errors=True)
    with tempfile.TemporaryDirectory() as tmp:
        scratch = pathlib.Path(tmp)
        obj_corpus(unscatter, scratch)
        gltf_corpus(unscatter, scratch)
        ply_corpus()
        threemf_corpus()
        vrml_corpus()
        texture_corpus(scratch)
        profile_corpus()
        measured_patches_corpus()
    for folder in sorted(CORPUS.iterdir()):
        files = list(folder.iterdir())
        print("%-13s %2d files, %6d bytes" % (folder.name, len(files), sum(f.stat().st_size for f in files)))


if __name__ == "__main__":
    main()
