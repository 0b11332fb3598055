# SPDX-License-Identifier: GPL-3.0-or-later
"""Bad input: a clear report, and nothing changed."""

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, read_colors, select_only


FIELDS = {'FLOAT': ('value', 1, np.float32), 'INT': ('value', 1, np.int32), 'BOOLEAN': ('value', 1, bool),
          'INT8': ('value', 1, np.int32), 'INT32_2D': ('value', 2, np.int32),
          'FLOAT2': ('vector', 2, np.float32), 'FLOAT_VECTOR': ('vector', 3, np.float32),
          'FLOAT_COLOR': ('color', 4, np.float32), 'BYTE_COLOR': ('color', 4, np.float32),
          'QUATERNION': ('value', 4, np.float32)}


def snapshot(mesh):
    """Every attribute of a mesh, name -> (type, domain, values), and the active color."""
    state = {}
    for attribute in mesh.attributes:
        field, width, dtype = FIELDS[attribute.data_type]
        values = np.empty(len(attribute.data) * width, dtype)
        attribute.data.foreach_get(field, values)
        state[attribute.name] = (attribute.data_type, attribute.domain, values.tobytes())
    return state, mesh.color_attributes.active_color_name


def assert_error(match, **options):
    with pytest.raises(RuntimeError, match=match):
        bpy.ops.lambert_bake.bake(**options)


@pytest.fixture
def lit_sphere(scene):
    sphere = add_sphere()
    sphere.data.color_attributes.new("Paint", 'BYTE_COLOR', 'CORNER')
    add_light('POINT', location=(2.0, 2.0, 2.0), energy=100.0)
    select_only(sphere)
    return sphere


def test_no_mesh_selected(lit_sphere):
    select_only()
    before = snapshot(lit_sphere.data)
    assert_error("No mesh selected")
    assert snapshot(lit_sphere.data) == before


def test_no_lights(scene):
    sphere = add_sphere()
    select_only(sphere)
    before = snapshot(sphere.data)
    assert_error("No lights")
    assert snapshot(sphere.data) == before


def test_hidden_lights_count_as_no_lights(lit_sphere):
    bpy.data.objects["Point"].hide_render = True
    assert_error("No lights")


def test_non_mesh_is_skipped_with_a_warning(lit_sphere, capfd):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(camera)
    select_only(lit_sphere, camera)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    assert "Warning: Skipped 'Camera': it is a camera, not a mesh" in capfd.readouterr().out
    assert "LambertBake" in lit_sphere.data.color_attributes


def test_only_non_meshes_selected(lit_sphere):
    select_only(bpy.data.objects["Point"])
    assert_error("No mesh selected")


def test_a_linked_mesh_is_skipped_with_a_warning_untouched_and_the_rest_bake(lit_sphere, tmp_path, capfd):
    library = tmp_path / "library.blend"
    bpy.data.libraries.write(str(library), {lit_sphere.data})
    with bpy.data.libraries.load(str(library), link=True) as (source, target):
        target.meshes = ["Sphere"]
    linked_mesh = target.meshes[0]
    assert linked_mesh.library is not None
    linked = bpy.data.objects.new("Linked", linked_mesh)
    bpy.context.scene.collection.objects.link(linked)
    select_only(linked, lit_sphere)
    before = snapshot(linked_mesh)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    assert "Skipped 'Linked': its mesh 'Sphere' is linked from a library" in capfd.readouterr().out
    assert snapshot(linked_mesh) == before
    assert "LambertBake" in lit_sphere.data.color_attributes
    select_only(linked)
    assert_error("No mesh selected \\(Skipped 'Linked'")


def test_mesh_without_vertices_writes_nothing(lit_sphere):
    empty = bpy.data.objects.new("Empty", bpy.data.meshes.new("Empty"))
    bpy.context.scene.collection.objects.link(empty)
    select_only(empty)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    assert len(empty.data.attributes) == len(bpy.data.meshes.new("Fresh").attributes)
    assert "LambertBake" not in empty.data.attributes


def test_light_exactly_at_a_vertex(lit_sphere):
    top = max(lit_sphere.data.vertices, key=lambda v: v.co.z)
    for kind in ('POINT', 'SPOT', 'AREA'):
        add_light(kind, f"On{kind}", location=tuple(top.co), energy=1000.0)
    bpy.data.objects["Point"].hide_render = True
    for method in ('REFERENCE', 'SQRT_TABLE', 'INTEGRATED'):
        bpy.ops.lambert_bake.bake(method=method, attribute_name=method)
        colors = read_colors(lit_sphere.data, method)
        assert np.all(np.isfinite(colors))
        assert np.all(colors[top.index, :3] == 0.0)


def test_flattened_object_has_zero_normals_and_gives_zero(lit_sphere):
    """Scale 0 along Z turns the equator's normals into zero vectors."""
    lit_sphere.scale = (1.0, 1.0, 0.0)
    add_light('SUN', "Side", target=(-1.0, 0.0, 0.0), energy=5.0)
    bpy.data.objects["Point"].hide_render = True
    equator = [v.index for v in lit_sphere.data.vertices if v.normal.z == 0.0]
    assert equator
    for method in ('REFERENCE', 'SQRT_TABLE', 'INTEGRATED'):
        bpy.ops.lambert_bake.bake(method=method, attribute_name=method)
        colors = read_colors(lit_sphere.data, method)
        assert np.all(np.isfinite(colors))
        assert np.all(colors[equator, :3] == 0.0)


@pytest.mark.parametrize('existing,domain,kind', [
    ('FLOAT', 'POINT', "an attribute"),
    ('FLOAT_COLOR', 'CORNER', "a color attribute"),
    ('BYTE_COLOR', 'POINT', "a color attribute"),
])
def test_existing_attribute_of_another_kind(lit_sphere, existing, domain, kind):
    lit_sphere.data.attributes.new("LambertBake", existing, domain)
    before = snapshot(lit_sphere.data)
    assert_error(f"Mesh 'Sphere' already has {kind} 'LambertBake' \\({existing} on {domain}\\), "
                 f"not FLOAT_COLOR on POINT: choose another name, or enable Overwrite")
    assert snapshot(lit_sphere.data) == before
    assert bpy.ops.lambert_bake.bake(overwrite=True) == {'FINISHED'}
    attribute = lit_sphere.data.attributes["LambertBake"]
    assert (attribute.data_type, attribute.domain) == ('FLOAT_COLOR', 'POINT')
    after, _ = snapshot(lit_sphere.data)
    untouched = {name: value for name, value in before[0].items() if name != "LambertBake"}
    assert {name: after[name] for name in untouched} == untouched


@pytest.mark.parametrize('name,match', [
    ("position", "already has an attribute 'position'.*choose another name$"),
    (".corner_vert", "starts with '.'"),
    ("", "attribute name is empty"),
])
def test_required_and_internal_names_are_never_replaced(lit_sphere, name, match):
    before = snapshot(lit_sphere.data)
    assert_error(match, attribute_name=name, overwrite=True)
    assert snapshot(lit_sphere.data) == before


@pytest.mark.parametrize('size', [1, 0, 1_000_002])
def test_table_size_out_of_range(lit_sphere, size):
    before = snapshot(lit_sphere.data)
    assert_error(f"Table size {size} is out of range: it must be from 2 to 1,000,001",
                 method='INTEGRATED', table_size=size)
    assert snapshot(lit_sphere.data) == before


NAN, INF = float('nan'), float('inf')


# Blender stores an infinite colour or location as the largest float, and clamps an
# infinite spot size to 180 degrees: those are refused as out of range, or valid.
@pytest.mark.parametrize('setting,value', [
    ('energy', NAN), ('energy', INF), ('color', NAN), ('color', INF), ('location', NAN),
    ('location', INF), ('spot_size', NAN), ('spot_blend', NAN)])
def test_non_finite_light_parameters(lit_sphere, setting, value):
    spot = add_light('SPOT', "Bad", location=(0.0, 0.0, 3.0), energy=10.0)
    target = spot if setting == 'location' else spot.data
    setattr(target, setting, (value, 0.0, 0.0) if setting in ('color', 'location') else value)
    before = snapshot(lit_sphere.data)
    assert_error("Light 'Bad': its .* is (not finite|beyond 1e\\+30)")
    assert snapshot(lit_sphere.data) == before


def test_topology_changing_modifier_is_an_error_naming_the_object(lit_sphere):
    lit_sphere.modifiers.new("Subdivision", 'SUBSURF')
    before = snapshot(lit_sphere.data)
    assert_error("Object 'Sphere': its modifiers change the topology .*Subdivision \\(Subsurf\\)",
                 topology_modifiers='REFUSE')
    assert snapshot(lit_sphere.data) == before


def test_edit_mode_is_refused(lit_sphere):
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        with pytest.raises(RuntimeError, match="Switch to Object or Vertex Paint Mode"):
            bpy.ops.lambert_bake.bake()
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')


def test_one_bad_object_stops_all_before_any_write(lit_sphere):
    other = add_sphere("Other", location=(4.0, 0.0, 0.0))
    other.modifiers.new("Subdivision", 'SUBSURF')
    select_only(lit_sphere, other)
    assert_error("Object 'Other'", topology_modifiers='REFUSE')
    assert "LambertBake" not in lit_sphere.data.attributes


def test_shared_mesh_is_baked_once_with_a_warning(lit_sphere, capfd):
    twin = bpy.data.objects.new("Twin", lit_sphere.data)
    bpy.context.scene.collection.objects.link(twin)
    select_only(lit_sphere, twin)
    bpy.ops.lambert_bake.bake()
    assert "Skipped 'Twin': it shares its mesh with 'Sphere'" in capfd.readouterr().out


@pytest.mark.parametrize('option,value', [('intensity', NAN), ('intensity', INF), ('intensity', 1e38),
                                          ('ambient', (NAN, 0.0, 0.0)), ('ambient', (0.0, INF, 0.0)),
                                          ('ambient', (0.0, 0.0, 3e38))])
@pytest.mark.parametrize('where', ['operator', 'scene'])
def test_non_finite_or_overflowing_intensity_and_ambient(lit_sphere, option, value, where):
    """Refused like a light's NaN, before anything is written; Blender stores inf as 3.4e38."""
    label = "intensity" if option == 'intensity' else "ambient colour"
    before = snapshot(lit_sphere.data)
    if where == 'scene':
        setattr(bpy.context.scene.lambert_bake, option, value)
        assert_error(f"The bake's {label} is (not finite|beyond 1e\\+30)")
    else:
        assert_error(f"The bake's {label} is (not finite|beyond 1e\\+30)", **{option: value})
    assert snapshot(lit_sphere.data) == before


def test_the_limit_as_typed_is_a_valid_intensity(lit_sphere):
    assert bpy.ops.lambert_bake.bake(intensity=1e30) == {'FINISHED'}
    assert np.all(np.isfinite(read_colors(lit_sphere.data, "LambertBake")))


@pytest.mark.parametrize('name,use', [("UVMap", "a UV map"), ("material_index", "material indices"),
                                      ("sharp_face", "flat shading"), ("sharp_edge", "sharp edges"),
                                      ("crease_edge", "edge creases")])
def test_names_blender_uses_are_never_replaced(lit_sphere, name, use):
    mesh = lit_sphere.data
    mesh.uv_layers.new(name="UVMap")
    mesh.attributes.new("material_index", 'INT', 'FACE')
    mesh.attributes.new("sharp_face", 'BOOLEAN', 'FACE')
    before = snapshot(mesh)
    assert_error(f"Attribute name '{name}' is Blender's own \\({use}\\)", attribute_name=name, overwrite=True)
    assert snapshot(mesh) == before and name not in mesh.color_attributes


@pytest.mark.parametrize('overwrite', [False, True])
def test_a_vertex_groups_name_is_refused_and_never_becomes_a_numbered_attribute(lit_sphere, overwrite):
    lit_sphere.vertex_groups.new(name="LambertBake")
    mesh = lit_sphere.data
    for _ in range(2):
        assert_error("Attribute name 'LambertBake' is a vertex group's on object 'Sphere'", overwrite=overwrite)
    assert not [name for name in mesh.attributes.keys() if name.startswith("LambertBake")]


@pytest.mark.parametrize('kind,words', [('EMPTY', "an empty"), ('ARMATURE', "an armature"), ('CAMERA', "a camera")])
def test_skipped_objects_are_named_in_good_english(lit_sphere, capfd, kind, words):
    data = {'EMPTY': None, 'ARMATURE': bpy.data.armatures.new("Bones"), 'CAMERA': bpy.data.cameras.new("Lens")}[kind]
    other = bpy.data.objects.new("Other", data)
    bpy.context.scene.collection.objects.link(other)
    select_only(lit_sphere, other)
    assert bpy.ops.lambert_bake.bake() == {'FINISHED'}
    assert f"Skipped 'Other': it is {words}, not a mesh" in capfd.readouterr().out
