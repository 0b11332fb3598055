# SPDX-License-Identifier: GPL-3.0-or-later
"""Run in a fresh bpy process by test_install.py: install the built zip into a throw-away
user extension repository, bake through the installed copy, then disable and enable it
three times.  Prints one JSON object with what it saw.

Usage: python installed_session.py EXTENSION.zip REPOSITORY_DIRECTORY
"""

import json
import os
import sys

import bpy
import addon_utils  # noqa: E402  (bpy puts Blender's modules on the path)


def fingerprint():
    """Everything registration can leave behind."""
    bases = (bpy.types.Operator, bpy.types.Panel, bpy.types.PropertyGroup, bpy.types.UIList, bpy.types.AddonPreferences)
    registered = {cls.__name__ for base in bases for cls in base.__subclasses__() if cls.is_registered}
    types = sorted(name for name in set(dir(bpy.types)) | registered if 'lambert' in name.lower())
    properties = sorted(f"{owner.__name__}.{prop.identifier}"
                        for owner in (bpy.types.Scene, bpy.types.Object, bpy.types.WindowManager,
                                      bpy.types.Mesh, bpy.types.Light)
                        for prop in owner.bl_rna.properties if 'lambert' in prop.identifier.lower())
    handlers = {name: len(getattr(bpy.app.handlers, name)) for name in dir(bpy.app.handlers)
                if not name.startswith('_') and isinstance(getattr(bpy.app.handlers, name), list)}
    operators = sorted(dir(bpy.ops.lambert_bake))
    return {'types': types, 'properties': properties, 'handlers': handlers, 'operators': operators}


def bake_a_sphere():
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=False)
    bpy.ops.mesh.primitive_uv_sphere_add()
    light = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    bpy.context.scene.collection.objects.link(light)
    bpy.context.view_layer.update()
    result = bpy.ops.lambert_bake.bake()
    attribute = bpy.context.active_object.data.color_attributes["LambertBake"]
    return sorted(result), max(value.color[0] for value in attribute.data)


def main(zip_path, directory):
    report = {'before': fingerprint()}
    bpy.ops.preferences.extension_repo_add(name="Throwaway", type='LOCAL', use_custom_directory=True,
                                           custom_directory=directory)
    repo = next(r for r in bpy.context.preferences.extensions.repos if r.name == "Throwaway")
    bpy.ops.extensions.package_install_files(filepath=zip_path, repo=repo.module, enable_on_install=True)
    module = f"bl_ext.{repo.module}.lambert_bake"
    report['module'] = module
    report['module_file'] = sys.modules[module].__file__
    report['enabled'] = module in bpy.context.preferences.addons
    report['bake'] = bake_a_sphere()
    report['cycles'] = []
    for _ in range(3):
        addon_utils.disable(module, default_set=True)
        disabled = fingerprint()
        addon_utils.enable(module, default_set=True)
        report['cycles'].append({'disabled': disabled, 'enabled': fingerprint()})
    report['first_enabled'] = report['cycles'][0]['enabled']
    report['bake_after_cycles'] = bake_a_sphere()
    preferences = bpy.context.preferences.addons[module].preferences
    preferences.attribute_name, preferences.threads = "FromPreferences", 2
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=False)   # a new file: its scene takes them
    settings = bpy.context.scene.lambert_bake
    report['preferred'] = [settings.attribute_name, settings.threads]
    settings.property_unset('attribute_name')   # a file of its own, saved without the preference
    saved = os.path.join(directory, "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=saved)
    bpy.ops.wm.open_mainfile(filepath=saved)
    report['saved_keeps'] = bpy.context.scene.lambert_bake.attribute_name
    print("REPORT " + json.dumps(report))


if __name__ == '__main__':
    main(*sys.argv[1:3])
