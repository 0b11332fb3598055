# SPDX-License-Identifier: GPL-3.0-or-later
"""Light linking as Cycles honours it: a light's receiver collection for its light, its
blocker collection for its shadows, with Include and Exclude entries; against Cycles."""

import bpy
import numpy as np
import pytest

from helpers import add_light, add_sphere, cycles_bake, select_only
from test_shadows import agreement, ours, stage  # noqa: F401 (the fixture)


def linking(name, entries):
    """A collection of (object, 'INCLUDE' or 'EXCLUDE') entries, for light linking."""
    collection = bpy.data.collections.new(name)
    for obj, _ in entries:
        collection.objects.link(obj)
    states = dict((obj.name, state) for obj, state in entries)
    for obj, entry in zip(collection.objects, collection.collection_objects):   # in the same order
        entry.light_linking.link_state = states[obj.name]
    return collection


@pytest.fixture
def linked(stage):
    """The floor and the cube, a ball; a key light whose blockers leave the cube out, a fill
    light whose receivers leave the floor out, a rim light blocked by the cube alone."""
    floor, cube = stage
    ball = add_sphere("Ball", location=(-1.4, -1.2, 1.0), radius=0.4)
    key = add_light('POINT', "Key", location=(-0.5, 0.4, 4.0), energy=300.0)
    fill = add_light('POINT', "Fill", location=(1.5, 1.0, 3.0), energy=200.0)
    rim = add_light('POINT', "Rim", location=(-1.0, -1.0, 3.0), energy=150.0)
    key.light_linking.blocker_collection = linking("Key Blockers", [(cube, 'EXCLUDE')])
    fill.light_linking.receiver_collection = linking("Fill Receivers", [(cube, 'INCLUDE'), (ball, 'INCLUDE')])
    rim.light_linking.blocker_collection = linking("Rim Blockers", [(cube, 'INCLUDE')])
    select_only(floor)
    return floor, cube, ball, [key, fill, rim]


def test_light_linking_against_cycles(linked):
    floor, cube, ball, lights = linked
    expected = cycles_bake(floor, lights, 1)[:, 0]
    got = ours(floor)
    share, error = agreement(got, expected, ours(floor, shadows=False, attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)
    for light in lights:   # the same scene without linking is far from it: the linking is what is tested
        light.light_linking.receiver_collection = light.light_linking.blocker_collection = None
    unlinked = ours(floor, attribute_name="Unlinked")
    assert np.abs(unlinked - expected).mean() > 0.1 * expected.mean()


def test_a_receiver_collection_of_excluded_objects_lights_everything_else(linked):
    floor, cube, ball, (key, fill, rim) = linked
    for light in (key, rim):
        light.hide_render = True
    fill.light_linking.receiver_collection = linking("Not the Floor", [(floor, 'EXCLUDE')])
    assert np.all(ours(floor) == 0.0)
    got = ours(ball)
    assert got.max() > 0.05
    share, error = agreement(got, cycles_bake(ball, [fill], 1)[:, 0], ours(ball, shadows=False,
                                                                            attribute_name="Unshadowed"))
    assert share >= 0.99 and error <= 0.02, (share, error)

