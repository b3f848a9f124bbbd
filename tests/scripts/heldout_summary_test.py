"""scripts/heldout_summary.py on small outputs written in the formats of bench_template --corpus,
bench_keying_accuracy and icp_accuracy: each target is judged from the right figure, the session that
misses it is named, and a performer without figures counts as a target not met.

    python3 -m unittest -v heldout_summary_test      (from tests/scripts)
"""

import contextlib
import io
import os
import tempfile
import unittest

import script_module

heldout_summary = script_module.load("heldout_summary", "heldout_summary.py")

TEMPLATES = """template builder on the 'heldout' corpus: 2 performers
over the 2 usable performers (0 not usable)
  joint          | centre mean  centre max |   bone mean    bone max
  Hips           |        0.57        1.26 |        0.94        1.45
  LeftArm        |        0.78        4.36 |        0.76        2.59
summary: joint centres mean 0.78 cm, worst 4.36 cm; limb bone lengths mean 0.65 cm, worst 2.96 cm; 2 of 2 usable
"""

KEYING = """summary (held-out split; every case above pooled)
studio             IoU  mean camera       worst camera    worst frame
soft            0.9982       0.9982    0.9968 (cam07)         0.9879
hard            0.9969       0.9969    0.9908 (cam14)         0.9804
hard_uneven     0.9967       0.9966    0.9712 (cam11)         0.9617
"""

M = "hierarchical ICP, scan + trial template"
S = "hierarchical ICP, scan template"


def session_table(name, frames, torso, hips):
    return f"""### {name} ({frames} frames)

| segment | {S} | {M} |
|---|---|---|
| torso (direction RMSE, deg) | 9.00 | {torso:.2f} |
| Hips (joint centre, mean cm) | 9.00 | {hips:.2f} |
| frames ok / poor / failed | 1 / 1 / 0 | 1 / 1 / 0 |

"""


TRACKING = (session_table("walk_07_01", 40, 1.25, 0.61) + session_table("salsa_60_10", 90, 3.05, 1.11) + f"""
### summary over sessions (direction RMSE, deg: left/right the worse; joint centres mean cm)

| session | method | torso | upper arms | forearms | thighs | shins | worst | joints (cm) | ok / poor / failed | ms per frame | cut off by the volume | inside: ok / poor / failed | inside: worst over ok (deg) | inside: joints over ok (cm) |
|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|
| walk_07_01 | {S} | 9 | 9 | 9 | 9 | 9 | 9 | 9 | 1 / 39 / 0 | 999.0 | 0 | 1 / 39 / 0 | 99.00 | 9.00 |
| walk_07_01 | {M} | 1.25 | 2.50 | 2.60 | 1.70 | 1.80 | 2.60 | 0.93 | 40 / 0 / 0 | 43.4 | 4 | 36 / 0 / 0 | 2.60 | 0.93 |
| salsa_60_10 | {M} | 3.05 | 16.98 | 26.11 | 2.90 | 2.92 | 26.11 | 1.77 | 38 / 52 / 0 | 230.0 | 0 | 38 / 52 / 0 | 13.19 | 1.20 |
""")


def run(files):
    with tempfile.TemporaryDirectory() as d:
        for name, text in files.items():
            with open(os.path.join(d, name), "w") as f:
                f.write(text)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            heldout_summary.sys.argv = ["heldout_summary.py", d]
            code = heldout_summary.main()
        return code, out.getvalue()


def row(text, start):
    for line in text.splitlines():
        if line.startswith("| " + start):
            return line
    raise AssertionError(f"no row starting with {start!r} in:\n{text}")


class HeldoutSummaryTest(unittest.TestCase):
    def test_each_target_is_judged_from_its_figure(self):
        code, text = run({"templates.txt": TEMPLATES, "keying.txt": KEYING, "tracking-heldout-02.txt": TRACKING})
        self.assertEqual(code, 0)
        self.assertIn("0.78 cm", row(text, "template joint centres, mean"))
        self.assertTrue(row(text, "template joint centres, mean").endswith("| met |"))
        # 4.36 cm worst is over the 4 cm target.
        self.assertIn("not met", row(text, "template joint centres, worst"))
        self.assertTrue(row(text, "limb bone lengths").endswith("| met |"))
        # The salsa misses the segment and frames-ok targets and is named; the walk's figures are
        # those inside the volume (36 of 36 ok), not those of all frames.
        seg = row(text, "segment direction RMSE")
        self.assertIn("13.19 deg (heldout-02 salsa_60_10)", seg)
        self.assertIn("1 of 2 sessions within", seg)
        frames = row(text, "frames ok")
        self.assertIn("42.2 % (heldout-02 salsa_60_10)", frames)
        self.assertIn("1 of 2 sessions", frames)
        self.assertTrue(row(text, "tracked joint centres").endswith("| met |"))
        self.assertIn("230.0 ms", row(text, "time per frame"))
        # Keying: the hard studio meets both, the uneven one has a camera below 0.98; soft is not a target.
        self.assertTrue(row(text, "keying, hard shadows").endswith("| met |"))
        self.assertIn("0.9712 (cam11)", row(text, "keying, hard_uneven"))
        self.assertIn("not met", row(text, "keying, hard_uneven"))
        self.assertNotIn("keying, soft", text)
        self.assertIn("4 of 9 targets met.", text)
        # The tables take the refined template's column, not the scan's.
        self.assertIn("| heldout-02 | walk_07_01 | 40 | 4 | 36 / 36 | 2.60 |", text)
        self.assertIn("| torso | 1.25 | 3.05 |", text)
        self.assertIn("| Hips | 0.61 | 1.11 |", text)
        self.assertIn("| LeftArm | 0.78 | 4.36 | 0.76 | 2.59 |", text)

    def test_a_performer_without_figures_is_a_target_not_met(self):
        code, text = run({"tracking-heldout-05.txt": "heldout-05: the template builder refused the scan\n"})
        self.assertEqual(code, 0)
        self.assertIn("not met", row(text, "tracking heldout-05"))
        self.assertIn("0 of 1 targets met.", text)


if __name__ == "__main__":
    unittest.main()
