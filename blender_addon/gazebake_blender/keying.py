"""Writing the bake into the scene: the gaze Action (or keys merged into the
user's), lid bones and shape keys, and the gaze's own NLA track."""
import bpy
import mathutils

from . import aim, compat, core, fcurves


def write_actions(plan, track, viewer_samples=None):
    """Writes the bake into the scene: the only step that changes it. The
    baker did the retargeting (the track's "bones"); this keys its answer."""
    frames = [plan.start + k for k in range(len(track["frames"]["t"]))]
    baked = {bone["name"]: bone for bone in track["bones"]}
    # Rotation keys: every chosen bone, but aim targets, which get locations.
    rotated = {key: name for key, name in plan.bones.items()
               if not (plan.aim and key in ("left_eye", "right_eye"))}
    into = plan.into_action
    action = _user_action(plan.armature, plan.action_name) if into else _fresh_action(plan.action_name)
    new_curve = compat.ensure_fcurve if into else compat.new_fcurve
    set_keys = _key_writer(into, plan.armature)
    bone_paths = [fcurves.bone_path(name) for name in list(plan.bones.values()) + [l[0] for l in plan.lids]]
    curves = {}
    keyed = {}
    with compat.keying(plan.armature, action):
        for key, name in rotated.items():
            rotations = [(q[3], q[0], q[1], q[2]) for q in baked[name]["rotation"]]
            layered = plan.layered and key == "head"
            if layered:
                rotations = _head_over_user(plan, baked[name])
            # In the bone's own rotation mode: the user's keys keep playing
            # outside the bake and wherever the gaze is muted.
            mode = plan.armature.pose.bones[name].rotation_mode
            prop, channels = fcurves.rotation_channels(mode, rotations)
            path = fcurves.bone_path(name, prop)
            keyed[key] = rotations
            curves[key] = []
            # The frames the baker kept for this bone (reduced keys), or all.
            kept = baked[name].get("keys", range(len(frames))) \
                if fcurves.keeps_reduced_rotation_keys(mode) and not layered else range(len(frames))
            for index, values in enumerate(channels):
                curve = new_curve(action, plan.armature, path, index)
                set_keys(curve, [frames[k] for k in kept], [values[k] for k in kept])
                curves[key].append(curve)
        if plan.aim:
            # Keyed once placed (below); made here, with the other curves.
            for key in ("left_eye", "right_eye"):
                path = fcurves.bone_path(plan.bones[key], "location")
                curves[key] = [new_curve(action, plan.armature, path, index) for index in range(3)]
        _key_lids(plan, action, frames, track["frames"]["blink"], new_curve, set_keys)
    if not into:
        place_on_gaze_track(plan.armature, action, frames[0], bone_paths)
    if plan.aim:
        oriented = {key: _armature_orientations(plan, baked[name])
                    for key, name in (("head", plan.bones["head"]), ("left_eye", plan.pivots["left_eye"]),
                                      ("right_eye", plan.pivots["right_eye"]))}
        located = aim.aim(plan, frames, oriented, curves, viewer_samples, keyed)
        for key in ("left_eye", "right_eye"):
            values, tolerance = located[key]
            for index in range(3):
                set_keys(curves[key][index], *fcurves.kept_keys(frames, values[index], tolerance))
    if plan.shape:
        keys, shape = plan.shape
        name = plan.action_name + "_blink"
        blink_action = _user_action(keys, name) if into else _fresh_action(name)
        path = fcurves.shape_key_path(shape)
        paths = [path]
        set_keys = _key_writer(into, keys)
        with compat.keying(keys, blink_action):
            curve = new_curve(blink_action, keys, path, 0)
            set_keys(*_weight_keys(plan, curve, frames, track["frames"]["blink"]))
            lid_pitch = track["frames"].get("lid_pitch_deg")
            if lid_pitch and plan.lid_shapes:
                up, down = core.lid_weights(lid_pitch, plan.lid_range_deg)
                for key, values in (("up", up), ("down", down)):
                    if key in plan.lid_shapes:
                        lid_path = fcurves.shape_key_path(plan.lid_shapes[key])
                        set_keys(*_weight_keys(plan, new_curve(blink_action, keys, lid_path, 0), frames, values))
                        paths.append(lid_path)
        if not into:
            place_on_gaze_track(keys, blink_action, frames[0], paths)
    return action


def _head_over_user(plan, baked_head):
    """The head's basis per frame over the user's animation: the user's own
    basis, then the turn the baker added (its world orientation relative to
    the head's rest, the baker having aimed from the user's animated head),
    so the head's pose is the user's pose turned by what the gaze needs."""
    rest_inverse = plan.armature.data.bones[plan.bones["head"]].matrix_local.to_quaternion().inverted()
    return [tuple((user @ rest_inverse @ wanted).normalized())
            for user, wanted in zip(plan.user_head_basis, _armature_orientations(plan, baked_head))]


def _armature_orientations(plan, baked_bone):
    """A baked bone's world orientations per frame (the track's
    "world_rotation"), in the armature's space when the bake began."""
    to_armature = plan.rest_world.to_quaternion().inverted()
    return [to_armature @ mathutils.Quaternion(core.orientation_from_track(q)) for q in baked_bone["world_rotation"]]


def _key_writer(into, datablock):
    """How keys go onto a curve of `datablock`'s: merged into the user's
    action over the range (which plays as before outside it), or set on a
    fresh curve."""
    if not into:
        return fcurves.set_keys

    def merge(curve, frames, values):
        fcurves.merge_keys(curve, frames, values, static=_property_value(datablock, curve))
    return merge


def _property_value(datablock, curve):
    """The value of the property `curve` animates, as it stands unanimated."""
    value = datablock.path_resolve(curve.data_path)
    try:
        return value[curve.array_index]
    except TypeError:
        return value


def _weight_error(plan):
    return plan.key_errors[1] if plan.key_errors is not None else None


def _weight_keys(plan, curve, frames, values):
    """(curve, frames, values) of a weight channel: the keys within the weight
    error (holds exact), or every frame."""
    return (curve,) + fcurves.kept_keys(frames, values, _weight_error(plan))


def _key_lids(plan, action, frames, blink, new_curve, set_keys):
    """Lid bones blend from their rest pose to the captured closed pose by the
    blink curve: location and scale linearly, rotation by slerp (in the bone's
    own rotation mode); keyed where the blink keeps keys (its weight error
    bounds the blend's)."""
    if plan.lids:
        frames, blink = fcurves.kept_keys(frames, blink, _weight_error(plan))
    for name, location, rotation, scale in plan.lids:
        closed = mathutils.Quaternion(rotation)
        rotations = [tuple(mathutils.Quaternion().slerp(closed, w)) for w in blink]
        channels = (("location", [[w * location[i] for w in blink] for i in range(3)]),
                    fcurves.rotation_channels(plan.armature.pose.bones[name].rotation_mode, rotations),
                    ("scale", [[1.0 + w * (scale[i] - 1.0) for w in blink] for i in range(3)]))
        for prop, per_index in channels:
            path = fcurves.bone_path(name, prop)
            for index, values in enumerate(per_index):
                set_keys(new_curve(action, plan.armature, path, index), frames, values)


def _user_action(datablock, name):
    """The datablock's active action, or a new one called `name` made active."""
    data = datablock.animation_data or datablock.animation_data_create()
    if data.action is None:
        compat.assign_action(datablock, bpy.data.actions.new(name))
    return data.action


def _fresh_action(name):
    """A new, empty action called `name`; a previous gaze action of that name
    is removed (the bake replaces it, and only it)."""
    old = bpy.data.actions.get(name)
    if old is not None:
        for datablock in _users_of(old):
            _forget_gaze(datablock, old)
        bpy.data.actions.remove(old)
    return bpy.data.actions.new(name)


def _users_of(action):
    found = []
    for collection in (bpy.data.objects, bpy.data.shape_keys):
        for datablock in collection:
            data = datablock.animation_data
            if data is None:
                continue
            if data.action == action or any(strip.action == action
                                            for track in data.nla_tracks for strip in track.strips):
                found.append(datablock)
    return found


def _forget_gaze(datablock, action):
    data = datablock.animation_data
    if data.action == action:
        data.action = None
    for track in list(data.nla_tracks):
        if track.name == core.GAZE_TRACK or any(strip.action == action for strip in track.strips):
            data.nla_tracks.remove(track)


def place_on_gaze_track(datablock, action, first_frame, driven_paths):
    """Puts the gaze `action` on its own NLA track, above everything the user
    has. The user's active action stays active unless it animates what the gaze
    drives; then it is pushed down into a strip of its own (as Blender's Push
    Down does), so the rig plays both and the gaze wins where they overlap."""
    data = datablock.animation_data or datablock.animation_data_create()
    user_action = data.action
    for track in list(data.nla_tracks):
        if track.name == core.GAZE_TRACK:
            data.nla_tracks.remove(track)
    if user_action is not None and user_action != action:
        touched = any(curve.data_path.startswith(tuple(driven_paths))
                      for curve in compat.fcurves(user_action, datablock))
        if touched:
            slot = compat.active_slot(datablock)
            down = data.nla_tracks.new()
            down.name = user_action.name
            strip = down.strips.new(user_action.name, int(user_action.frame_range[0]), user_action)
            compat.set_strip_slot(strip, slot)
            data.action = None
            user_action = None
    track = data.nla_tracks.new()
    track.name = core.GAZE_TRACK
    strip = track.strips.new(action.name, int(first_frame), action)
    compat.set_strip_slot(strip, compat.slot_for(action, datablock))
    strip.blend_type = "REPLACE"
    strip.extrapolation = "NOTHING"

