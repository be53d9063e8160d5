"""The add-on reads the baker's answer as untrusted: every bad answer (a
truncated, non-UTF-8, deeply nested or wrong-shaped track, a failure whose
message is not UTF-8 or holds terminal controls) becomes one BakeError with a
one-line message, never another exception; and a baker that prints far more
than a pipe holds does not block the bake. Fake bakers (shell scripts) stand
in for gazebake. Runs in Blender's Python (the add-on's own) or any Python 3:

    blender -b --factory-startup --python test_baker_answers.py -- ADDON_DIR WORK_DIR

Prints PASS and exits 0 when all holds.
"""
import os
import stat
import sys
import time

ARGS = sys.argv[sys.argv.index("--") + 1:]
ADDON, WORK = ARGS[0], ARGS[1]
sys.path.insert(0, os.path.join(ADDON, "gazebake_blender"))
import core  # noqa: E402  (bpy-free)

FAILURES = []


def check(ok, message):
    if not ok:
        FAILURES.append(message)
        print("FAIL: " + message)


def fake_baker(name, body):
    """A shell script that acts as the baker; $OUT is the track it is asked for."""
    path = os.path.join(WORK, name + ".sh")
    with open(path, "w") as f:
        f.write('#!/bin/sh\nfor a in "$@"; do prev="$last"; last="$a"; '
                'if [ "$prev" = "--out" ]; then OUT="$a"; fi; done\n' + body + "\n")
    os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR)
    return path


def run(baker, timeout=60):
    folder = os.path.join(WORK, os.path.basename(baker) + ".d")
    os.makedirs(folder, exist_ok=True)
    bake = core.BakerRun(baker, folder, {"format": "gazebake-head"}, {"keyframes": []}, "natural", 1, 24, 1.0)
    bake.start()
    started = time.monotonic()
    while True:  # as the modal operator polls
        answer = bake.poll()
        if answer is not None:
            return answer
        if time.monotonic() - started > timeout:
            bake.kill()
            raise TimeoutError("no answer within %d s" % timeout)
        time.sleep(0.01)


def expect_error(name, body, wanted):
    baker = fake_baker(name, body)
    try:
        run(baker)
    except core.BakeError as error:
        message = str(error)
        check(wanted in message, "%s: the error '%s' does not say '%s'" % (name, message, wanted))
        check("\n" not in message and all(c.isprintable() for c in message),
              "%s: the error is not one printable line: %r" % (name, message))
        return
    except Exception as error:  # noqa: BLE001  (any other exception is the defect)
        check(False, "%s: %s escaped as %s: %s" % (name, "a bad answer", type(error).__name__, error))
        return
    check(False, "%s: a bad answer was taken as a track" % name)


GOOD_TRACK = '{"format": "gazebake-track", "frames": {"t": [0.0]}, "events": []}'

# A baker that says 4 MB on each stream before answering: the bake must not block.
chatty = fake_baker("chatty", "head -c 4000000 /dev/zero | tr '\\0' x; head -c 4000000 /dev/zero | tr '\\0' y >&2; "
                    "printf '%s' '" + GOOD_TRACK + "' > \"$OUT\"")
try:
    answer = run(chatty, timeout=60)
    check(answer.get("format") == "gazebake-track", "the chatty baker's track was not read: %r" % answer)
except TimeoutError:
    check(False, "a baker that prints more than a pipe holds blocked the bake")

expect_error("truncated", "printf '%s' '{\"format\": \"gazebake-track\", \"frames\": {\"t\": [0.' > \"$OUT\"",
             "cannot be read")
expect_error("not_utf8", "printf '{\"format\": \"\\377\\376\", \"frames\": {}}' > \"$OUT\"", "cannot be read")
expect_error("nested", "head -c 200000 /dev/zero | tr '\\0' '[' > \"$OUT\"", "cannot be read")
expect_error("a_list", "printf '[1, 2, 3]' > \"$OUT\"", "is not a gazebake track")
expect_error("no_frames", "printf '{\"format\": \"gazebake-track\"}' > \"$OUT\"", "is not a gazebake track")
expect_error("missing", "true", "cannot be read")
expect_error("fails_not_utf8", "printf 'gazebake: error: bad \\377 name\\n' >&2; exit 2", "bad \ufffd name")
expect_error("fails_with_controls", "printf 'gazebake: error: \\033]0;title\\007 named\\n' >&2; exit 2",
             "\\x1b]0;title\\x07 named")
expect_error("fails_silently", "exit 3", "the baker failed (status 3)")

print("PASS" if not FAILURES else "FAILED: %d" % len(FAILURES))
sys.stdout.flush()
os._exit(0 if not FAILURES else 1)
