"""OpenDCX subpixel masks and flags from Python: two opaque surfaces that each cover half of a
pixel stay side by side when composited per subpixel (the default), the masks travel through
files as OpenDCX's FLOAT channels and come back as the same uint32 bits, and the compositor's
masked recording cuts out to its flat result.

Tolerances: the half-and-half cases are short dyadic fractions, exact in f32; the
compositor's recording is compared within one f32 ulp (tests/subpixel_edges.rs derives it).
"""

import numpy as np

import deepcut

LEFT = 0x0F0F0F0F0F0F0F0F  # subpixel columns 0-3 of every row
RIGHT = ~LEFT & 0xFFFFFFFFFFFFFFFF


def surface(z, rgb, mask, flags=0):
    sp1, sp2 = mask & 0xFFFFFFFF, mask >> 32
    return deepcut.Image(
        np.array([[1]]),
        {
            "Z": np.float32([z]),
            "A": np.float32([1.0]),
            "R": np.float32([rgb[0]]),
            "G": np.float32([rgb[1]]),
            "B": np.float32([rgb[2]]),
            deepcut.MASK_CHANNELS[0]: np.uint32([sp1]),
            deepcut.MASK_CHANNELS[1]: np.uint32([sp2]),
            deepcut.FLAGS_CHANNEL: np.uint32([flags]),
        },
    )


def rgba(flat):
    return [float(flat.channel(n)[0, 0]) for n in ("R", "G", "B", "A")]


def test_two_half_surfaces_stay_side_by_side():
    a, b = surface(1.0, (1, 0, 0), LEFT), surface(2.0, (0, 1, 0), RIGHT)
    assert rgba(deepcut.merge_flat([a, b])) == [0.5, 0.5, 0.0, 1.0]
    assert rgba(deepcut.merge_flat([a, b], subpixel=False)) == [1.0, 0.0, 0.0, 1.0]
    assert rgba(deepcut.cutout(a, [b])) == [0.5, 0.0, 0.0, 0.5]
    merged = deepcut.merge([a, b])
    assert sorted(merged.channel(deepcut.MASK_CHANNELS[0]).tolist()) == sorted([LEFT & 0xFFFFFFFF, RIGHT & 0xFFFFFFFF])
    assert rgba(deepcut.flatten(merged)) == [0.5, 0.5, 0.0, 1.0]
    # The triangle filter weighs the middle subpixels more; left and right halves still
    # weigh the same.
    assert rgba(deepcut.merge_flat([a, b], subpixel_filter="triangle")) == [0.5, 0.5, 0.0, 1.0]
    # Flat results carry no mask or flags channel.
    assert deepcut.flatten(merged).id_names == []


def test_a_matte_sample_holds_out_inside_its_image():
    matte = surface(1.0, (0.7, 0.7, 0.7), LEFT, deepcut.SAMPLE_FLAGS["matte"])
    behind = surface(2.0, (0, 1, 0), 0)
    assert rgba(deepcut.merge_flat([matte, behind])) == [0.0, 0.5, 0.0, 0.5]


def test_masks_are_stored_as_opendcx_floats(tmp_path):
    # A mask whose halves are NaN bit patterns as floats.
    mask = 0x7FC00001FFFFFFFE
    img = surface(1.0, (1, 0, 0), mask, 0x8005)
    path = tmp_path / "masked.exr"
    deepcut.write(img, path)
    back = deepcut.read(path)
    assert back.channel(deepcut.MASK_CHANNELS[0]).tolist() == [mask & 0xFFFFFFFF]
    assert back.channel(deepcut.MASK_CHANNELS[1]).tolist() == [mask >> 32]
    assert back.channel(deepcut.FLAGS_CHANNEL).tolist() == [0x8005]
    assert back.channel_types[deepcut.FLAGS_CHANNEL] == np.uint32


def test_the_compositors_masked_recording_cuts_out_to_its_flat_result():
    c = deepcut.Compositor(4, 3, subpixels=8, record=True)
    for y in range(3):
        for x in range(4):
            for sy in range(8):
                for sx in range(8):
                    # Front to back, as the compositor takes them by default.
                    u = x + (sx + 0.5) / 8
                    if u > 2.3:
                        c.add(x, y, 0.5, (0, 0, 0), 1.0, sx, sy, cutout=True)
                    if u < 1.7:
                        c.add(x, y, 1.0, (0.8, 0.1, 0.1), 1.0, sx, sy)
                    c.add(x, y, 3.0, (0.1, 0.1, 0.3), 0.4, sx, sy)
    flat = c.finish()
    elements, holdouts = c.finish_deep_masked()
    cut = deepcut.cutout(elements, [holdouts])
    for name in ("R", "G", "B", "A"):
        got, want = cut.channel(name), flat.channel(name)
        assert np.all(np.abs(got - want) <= np.spacing(np.maximum(np.abs(got), np.abs(want)))), name
