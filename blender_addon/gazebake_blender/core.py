"""The add-on's bpy-free core: frames, requests to the baker, its answer.

Blender is Z-up with characters facing -Y; gazebake is Y-up with characters
facing +Z. A Blender vector (x, y, z) is (x, z, -y) in gazebake's frame (C, a
rotation of -90 degrees about X). A rotation acting in the world, R, becomes
C R C^-1, which for a quaternion maps its vector part the same way. An object's
orientation (its local frame to the world) becomes C R: Blender cameras and
gazebake's viewer both look along their own -Z with +Y up, so the local frame
itself needs no change.
"""
import json
import math
import os
import subprocess
import tempfile

# Blender -> gazebake basis change (a proper rotation: -90 degrees about X).
C = ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0))


# The NLA track the gaze is placed on (the add-on's own; replaced by each bake).
GAZE_TRACK = "gazebake"


class BakeError(Exception):
    """A bake that cannot be done; the message is for the user."""


# Quaternions are (w, x, y, z) tuples.
def q_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def q_conj(q):
    return (q[0], -q[1], -q[2], -q[3])


def q_normalized(q):
    n = math.sqrt(sum(c * c for c in q))
    return tuple(c / n for c in q)


def to_gazebake_vector(v):
    return (v[0], v[2], -v[1])


def to_gazebake_quaternion(q):
    w, x, y, z = q
    return (w, x, z, -y)


# The quaternion of C: -90 degrees about X.
C_QUATERNION = (math.sqrt(0.5), -math.sqrt(0.5), 0.0, 0.0)


def orientation_to_gazebake(q):
    """An object's orientation (local to world) from Blender's world to gazebake's."""
    return q_normalized(q_mul(C_QUATERNION, q))


def orientation_request(q):
    """A Blender world orientation (w, x, y, z) as the baker's [x, y, z, w]."""
    w, x, y, z = orientation_to_gazebake(q)
    return [x, y, z, w]


def orientation_from_track(q):
    """A track's world orientation [x, y, z, w] as a Blender (w, x, y, z)."""
    return q_normalized(q_mul(q_conj(C_QUATERNION), (q[3], q[0], q[1], q[2])))


def head_request(head, left_eye, right_eye, forward, neck=None, neck_share=0.3, bones=None, torso=None):
    """A gazebake-head document from Blender world positions and forward, and
    the bones the baker retargets to (docs/characters.md)."""
    doc = {"format": "gazebake-head", "version": 1,
           "head_pivot": list(to_gazebake_vector(head)),
           "left_eye": list(to_gazebake_vector(left_eye)),
           "right_eye": list(to_gazebake_vector(right_eye)),
           "body_forward": list(to_gazebake_vector(forward))}
    if neck is not None:
        doc["neck_pivot"] = list(to_gazebake_vector(neck))
        doc["neck_share"] = neck_share
    if torso is not None:
        doc["torso_pivot"] = list(to_gazebake_vector(torso))
    if bones:
        doc["bones"] = bones
    return doc


def viewer_request(samples):
    """Viewer keyframes from (t, Blender position, Blender (w, x, y, z) rotation)."""
    keyframes = []
    for t, position, rotation in samples:
        w, x, y, z = orientation_to_gazebake(q_normalized(rotation))
        keyframes.append({"t": round(t, 9), "position": list(to_gazebake_vector(position)),
                          "rotation": [x, y, z, w]})
    return {"description": "sampled by the gazebake Blender add-on", "keyframes": keyframes}


def motion_request(samples):
    """The body's motion as --character-motion keyframes, from (t, Blender
    translation, Blender (w, x, y, z) rotation) of the neck base's world
    transform relative to its rest pose: the same transform in gazebake's axes."""
    if samples and all(sample[1:] == samples[0][1:] for sample in samples):
        samples = samples[:1]  # a still body: one keyframe holds for the whole bake
    keyframes = []
    for t, position, rotation in samples:
        w, x, y, z = to_gazebake_quaternion(q_normalized(rotation))
        keyframes.append({"t": round(t, 9), "position": list(to_gazebake_vector(position)),
                          "rotation": [x, y, z, w]})
    return {"description": "the body's motion, sampled by the gazebake Blender add-on",
            "keyframes": keyframes}


def conversation_from_markers(markers, fps, start_frame, end_frame, speakers):
    """Utterances from timeline markers, (frame, name) pairs: a marker named
    after a speaker (a target's name, or "self" for the character) starts its
    utterance, which lasts until the next such marker, a marker named "-", or
    the end of the range; other markers are left alone. Times in seconds from
    the first frame."""
    utterances, speaking, since = [], None, 0.0
    for frame, name in sorted(markers):
        t = (frame - start_frame) / fps
        if name != "-" and name not in speakers:
            continue
        if speaking is not None and t > since:
            utterances.append({"speaker": speaking, "t0": round(since, 6), "t1": round(t, 6)})
        speaking, since = (None if name == "-" else name), max(t, 0.0)
    end = (end_frame - start_frame) / fps
    if speaking is not None and end > since:
        utterances.append({"speaker": speaking, "t0": round(since, 6), "t1": round(end, 6)})
    return [u for u in utterances if u["t1"] > 0.0]


def conversation_from_text(text, source, speakers):
    """Utterances from a CSV text with the header speaker,t0,t1 (seconds from
    the bake's first frame; speaker a target's name or "self")."""
    lines = text.splitlines()
    if not lines or [c.strip() for c in lines[0].split(",")] != ["speaker", "t0", "t1"]:
        raise BakeError("%s:1: expected the header speaker,t0,t1" % source)
    utterances = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = [c.strip() for c in line.split(",")]
        if len(cells) != 3:
            raise BakeError("%s:%d: expected speaker,t0,t1" % (source, number))
        if cells[0] not in speakers:
            raise BakeError("%s:%d: '%s' is not a target nor self" % (source, number, cells[0]))
        try:
            t0, t1 = float(cells[1]), float(cells[2])
        except ValueError:
            raise BakeError("%s:%d: t0 and t1 must be numbers" % (source, number))
        if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
            raise BakeError("%s:%d: t0 must be before t1" % (source, number))
        utterances.append({"speaker": cells[0], "t0": t0, "t1": t1})
    utterances.sort(key=lambda u: u["t0"])
    return utterances


def speech_conversation(baker, strips, fps, start_frame):
    """Utterances (seconds from the bake's first frame) detected by the
    baker (`gazebake speech`) in sound strips: (speaker, file, the frame its
    sound starts at, the first frame shown, the last shown + 1). Strips whose
    sounds start together are read together, so one speaker's voice leaking
    into another's microphone is told apart; each utterance is cut to the
    part of its strip that is shown."""
    if not baker or not os.path.isfile(baker) or not os.access(baker, os.X_OK):
        raise BakeError("gazebake baker not found at '%s' (set it in the add-on's preferences)" % baker)
    together = {}
    for strip in strips:
        together.setdefault(strip[2], []).append(strip)
    utterances = []
    for sound_start in sorted(together):
        group = together[sound_start]
        command = [baker, "speech"] + ["%s=%s" % (speaker, path) for speaker, path, *_ in group]
        try:
            done = subprocess.run(command, stdin=subprocess.DEVNULL, capture_output=True, timeout=600)
        except (OSError, subprocess.TimeoutExpired) as error:
            raise BakeError("could not run the baker: %s" % error)
        if done.returncode != 0:
            message = done.stderr.decode("utf-8", "replace").strip().splitlines()
            raise BakeError(message[-1] if message else "gazebake speech failed (%d)" % done.returncode)
        offset = (sound_start - start_frame) / fps
        shown = {speaker: ((first - start_frame) / fps, (end - start_frame) / fps)
                 for speaker, _path, _start, first, end in group}
        for u in json.loads(done.stdout.decode("utf-8"))["conversation"]:
            low, high = shown[u["speaker"]]
            t0, t1 = max(u["t0"] + offset, low, 0.0), min(u["t1"] + offset, high)
            if t1 > t0:
                utterances.append({"speaker": u["speaker"], "t0": round(t0, 6), "t1": round(t1, 6)})
    utterances.sort(key=lambda u: (u["t0"], u["speaker"]))
    return utterances


def scene_request(targets, conversation):
    """A scene file for the baker: targets as (id, kind "person"/"object",
    salience), each with its trajectory in target_<index>.json beside it."""
    entries = []
    for index, (target_id, kind, salience) in enumerate(targets):
        entry = {"id": target_id, "kind": kind, "trajectory": "target_%d.json" % index}
        if kind == "object":
            entry["salience"] = salience
        entries.append(entry)
    return {"format": "gazebake-scene", "version": 1,
            "description": "sampled by the gazebake Blender add-on",
            "targets": entries, "conversation": conversation}


class BakerRun:
    """The baker, run on the request files written to `folder`: start() it,
    then poll() until it has an answer, or kill() it (a cancelled bake)."""

    def __init__(self, baker, folder, head, viewer, model, seed, fps, duration, motion=None, key_errors=None,
                 scene=None, targets=()):
        """With a scene (scene_request), `viewer` is its first target's
        trajectory and `targets` the others', in its order."""
        if not baker or not os.path.isfile(baker) or not os.access(baker, os.X_OK):
            raise BakeError("gazebake baker not found at '%s' (set it in the add-on's preferences)" % baker)
        names = ("head", "viewer", "track", "motion", "scene")
        paths = {name: os.path.join(folder, name + ".json") for name in names}
        if scene is not None:
            paths["viewer"] = os.path.join(folder, "target_0.json")
        documents = [("head", head), ("viewer", viewer), ("motion", motion), ("scene", scene)]
        for index, document in enumerate(targets, start=1):
            paths["target_%d" % index] = os.path.join(folder, "target_%d.json" % index)
            documents.append(("target_%d" % index, document))
        for name, document in documents:
            if document is not None:
                with open(paths[name], "w") as f:
                    f.write(json.dumps(document))  # json.dump would use the slow pure-Python encoder
        self.track_path = paths["track"]
        # The baker's messages go to a file, not a pipe: a pipe that nobody
        # drains while the modal bake polls would block a baker that says much.
        self.stderr_path = os.path.join(folder, "baker_stderr.txt")
        looked_at = ["--scene", paths["scene"]] if scene is not None else ["--viewer", paths["viewer"]]
        self.command = [baker, "bake"] + looked_at + ["--head", paths["head"], "--model", model,
                        "--seed", str(seed), "--fps", repr(float(fps)), "--start", "0",
                        "--duration", repr(float(duration)), "--out", paths["track"]]
        if motion is not None:
            self.command += ["--character-motion", paths["motion"]]
        # The baker says which frames each bone keeps within the rotation error.
        if key_errors is None:
            self.command += ["--keys", "all"]
        else:
            # Six digits: Blender keeps the settings as float32 (0.05 is 0.0500000007).
            self.command += ["--max-error-deg", "%.6g" % key_errors[0],
                             "--max-weight-error", "%.6g" % key_errors[1]]
        self.process = None

    def start(self):
        try:
            with open(self.stderr_path, "wb") as stderr:
                self.process = subprocess.Popen(self.command, stdin=subprocess.DEVNULL,
                                                stdout=subprocess.DEVNULL, stderr=stderr)
        except OSError as error:
            raise BakeError("could not run the baker: %s" % error)

    def poll(self, within=0.0):
        """None while the baker runs (waiting up to `within` seconds for it to
        end); then the track (or a BakeError)."""
        if within > 0:
            try:
                self.process.wait(timeout=within)
            except subprocess.TimeoutExpired:
                return None
        elif self.process.poll() is None:
            return None
        return self._answer()

    def _baker_said(self):
        """The baker's last line on stderr, as text (undecodable bytes replaced)."""
        try:
            with open(self.stderr_path, "rb") as f:
                f.seek(0, os.SEEK_END)
                f.seek(max(0, f.tell() - 65536))  # the last line is all that is shown
                text = f.read().decode("utf-8", errors="replace")
        except OSError:
            return ""
        lines = [line for line in text.strip().splitlines() if line.strip()]
        # Control characters would reach Blender's status bar raw.
        return "".join(c if c.isprintable() else "\\x%02x" % ord(c) for c in lines[-1]) if lines else ""

    def _answer(self):
        if self.process.returncode != 0:
            message = self._baker_said()
            raise BakeError(message or "the baker failed (status %d)" % self.process.returncode)
        # The answer is read as untrusted: whatever is wrong with it becomes one error.
        try:
            with open(self.track_path, encoding="utf-8") as f:
                track = json.load(f)
        except (OSError, UnicodeDecodeError, ValueError, RecursionError) as error:
            raise BakeError("the baker's answer %s cannot be read: %s"
                            % (self.track_path, str(error).splitlines()[0][:200]))
        if not isinstance(track, dict) or not isinstance(track.get("frames"), (dict, list)):
            raise BakeError("the baker's answer %s is not a gazebake track" % self.track_path)
        return track

    def wait(self, timeout=600):
        try:
            self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise BakeError("the baker took longer than %d s" % timeout)
        return self._answer()

    def kill(self):
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait()


def new_request_folder():
    return tempfile.mkdtemp(prefix="gazebake-")


RIG_NAMES_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "rig_names.json")


def rig_names():
    """The rig-name table the C++ detector compiles in (rig_names.json)."""
    with open(RIG_NAMES_PATH) as f:
        return json.load(f)


def normalised_name(name):
    """Lower case, ASCII letters and digits only, after any "prefix:", as the C++
    detector normalises (so "Head_\u00e4" is "head" in both; tests/rig_names_test.cpp
    runs both on the same names). Each character is kept or dropped before it
    is lowered: "\u0130".lower() is two characters, one of them ASCII."""
    return "".join(c.lower() for c in name.split(":")[-1] if c.isascii() and c.isalnum())


def prefix_free_names(name):
    """The normalised names after each separator ('_', '.', '-', ' ', '|') of
    the part after any "prefix:", longest first: what a bone answers to when
    its whole name matches nothing ("mixamorig_Head" is "head"), as the C++
    detector's PrefixFreeNames."""
    tail = name.split(":")[-1]
    names = [normalised_name(tail[i + 1:]) for i, c in enumerate(tail) if c in "_.- |"]
    return [n for n in names if n]


def profile_name_spellings(name):
    """A profile's bone name as files spell it: exactly, or with the prefix's
    ':' written '_' (after re-exports), as the C++ detector's ProfileNameSpellings."""
    return [name] + ([name.replace(":", "_")] if ":" in name else [])


# The bones a rig's table entry names, as the C++ detector reads them.
BONE_KEYS = ("left_eye", "right_eye", "head", "neck", "torso")


def model_turns_torso(model):
    """Whether a model (a preset name or a model file) turns the torso."""
    # natural and the scene presets built on it (docs/model.md, "Personalities").
    if model in ("natural", "attentive", "shy", "confident", "distracted", "tired"):
        return True
    if not model.lower().endswith(".json") or not os.path.isfile(model):
        return False
    try:
        with open(model) as f:
            section = json.load(f).get("torso", {})
    except (OSError, ValueError, AttributeError):
        return False  # the baker reports what is wrong with the file
    return isinstance(section, dict) and section.get("law") == "turning"


def lid_weights(lid_pitch_deg, range_deg):
    """The lid-up and lid-down shape key values for the lids' offsets (degrees,
    + up): full at range_deg, as the glTF writer's lid morphs."""
    up = [min(max(v / range_deg, 0.0), 1.0) for v in lid_pitch_deg]
    down = [min(max(-v / range_deg, 0.0), 1.0) for v in lid_pitch_deg]
    return up, down


def key_target_tolerance(max_error_deg, reach):
    """How far each location channel of an aim target may move from its key on
    every frame while the eye aimed at it turns by at most `max_error_deg`:
    `reach` is the least, over the frames, of the eye's distance to the
    target divided by how much the target's frame lengthens a location
    (so a location error e moves the target by at most e * sqrt(3) / reach of
    the distance, and the eye by at most the asin of that)."""
    return math.sin(math.radians(max_error_deg)) * reach / math.sqrt(3.0)


def reduce_linear_keys(values, max_error):
    """The frames (indices) a linearly interpolated channel keeps to play
    within `max_error` of a key on every frame, as the baker chooses them for
    glTF weights (docs/key-reduction.md): greedy farthest reach, holds exact,
    the first and last frame always kept."""
    count = len(values)
    if count <= 2:
        return list(range(count))
    held = [(k > 0 and values[k - 1] == values[k]) or (k + 1 < count and values[k + 1] == values[k])
            for k in range(count)]

    def fits(start, end):
        a, b = values[start], values[end]
        span = float(end - start)
        for k in range(start + 1, end):
            v = values[k]
            if abs(a + (k - start) / span * (b - a) - v) > max_error:
                return False
            if held[k] and (a != v or b != v):
                return False
        return True

    keys = [0]
    start = 0
    while start + 1 < count:
        good, bad = start + 1, count
        reach = 2
        while start + reach < count:
            if not fits(start, start + reach):
                bad = start + reach
                break
            good = start + reach
            reach *= 2
        if bad == count and good != count - 1:
            if fits(start, count - 1):
                good = count - 1
            else:
                bad = count - 1
        while bad - good > 1:
            mid = good + (bad - good) // 2
            if fits(start, mid):
                good = mid
            else:
                bad = mid
        keys.append(good)
        start = good
    return keys


def detect_rig(names, table=None):
    """What the table finds among bone `names`: a dict with the bones (or ""),
    the rig's name ("" for generic names), its mode ("rotation" or "aim") and a
    note for the panel."""
    table = table or rig_names()
    present = set(names)

    def spelled(name):  # the bone a profile's name is, or ""
        return next((s for s in profile_name_spellings(name) if name and s in present), "")

    found = {"left_eye": "", "right_eye": "", "head": "", "neck": "", "torso": "", "rig": "", "mode": "rotation",
             "note": "", "eye_bones": []}
    for profile in table["profiles"]:
        if all(spelled(name) for name in profile["when"]):
            found["rig"] = profile["name"]
            found["mode"] = profile["mode"]
            found["note"] = profile.get("note", "")
            found["eye_bones"] = [b for b in map(spelled, profile.get("eye_bones", [])) if b]
            for key in BONE_KEYS:
                candidates = [profile.get(key, "")] + (profile.get("neck_alternatives", []) if key == "neck" else [])
                found[key] = next((b for b in map(spelled, candidates) if b), "")
            break
    generic = table["generic"]
    for key in BONE_KEYS:
        if not found[key]:
            wanted = set(generic[key])
            found[key] = next((n for n in names if normalised_name(n) in wanted), "") or \
                next((n for n in names if any(p in wanted for p in prefix_free_names(n))), "")
    return found


def guess_blink_shape(names):
    generic = rig_names()["generic"]
    for wanted in (set(generic["blink"]), set(generic["blink_pair"])):
        match = next((n for n in names if normalised_name(n) in wanted), "")
        if match:
            return match
    return ""


# A Bezier F-curve segment as Blender plays it: from key (x0, y0) with its
# right handle to key (x3, y3) with its left handle, points (x, y).
def corrected_bezier(p0, p1, p2, p3):
    """The handles Blender plays the segment with: where their time spans
    overlap (more than the segment's), both are shortened by one factor
    (Blender's BKE_fcurve_correct_bezpart), so that time never runs back."""
    h1 = (p0[0] - p1[0], p0[1] - p1[1])
    h2 = (p3[0] - p2[0], p3[1] - p2[1])
    span, len1, len2 = p3[0] - p0[0], abs(h1[0]), abs(h2[0])
    if len1 + len2 == 0.0 or len1 + len2 <= span:
        return p0, p1, p2, p3
    factor = span / (len1 + len2)
    return (p0, (p0[0] - factor * h1[0], p0[1] - factor * h1[1]),
            (p3[0] - factor * h2[0], p3[1] - factor * h2[1]), p3)


def split_bezier(p0, p1, p2, p3, x):
    """The segment cut at time `x` (strictly inside it) into two that play as
    it did (de Casteljau at the parameter where its time is x): ((p0, q0, r0,
    s), (s, r1, q2, p3)), s the new key with its handles r0 and r1."""
    p0, p1, p2, p3 = corrected_bezier(p0, p1, p2, p3)

    def lerp(a, b, u):
        return (a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u)

    def time_at(u):
        v = 1.0 - u
        return v * v * v * p0[0] + 3 * v * v * u * p1[0] + 3 * v * u * u * p2[0] + u * u * u * p3[0]

    low, high = 0.0, 1.0  # time rises with u on a corrected segment
    for _ in range(60):
        middle = 0.5 * (low + high)
        if time_at(middle) < x:
            low = middle
        else:
            high = middle
    u = 0.5 * (low + high)
    q0, q1, q2 = lerp(p0, p1, u), lerp(p1, p2, u), lerp(p2, p3, u)
    r0, r1 = lerp(q0, q1, u), lerp(q1, q2, u)
    s = lerp(r0, r1, u)
    s = (x, s[1])
    return (p0, q0, r0, s), (s, r1, q2, p3)
