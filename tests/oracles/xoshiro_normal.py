"""Standard normal draws written from the generators' published definitions,
for checking the instruments' noise (bm_sensors.c) without its code.

- splitmix64: Steele, Lea & Flood (2014), 'Fast splittable pseudorandom number
  generators', OOPSLA; the constants of Vigna's reference splitmix64.c.
- xoshiro256**: Blackman & Vigna (2021), 'Scrambled linear pseudorandom number
  generators', ACM TOMS 47(4); reference xoshiro256starstar.c (state seeded
  with four splitmix64 outputs, as its authors advise).
- A double in [0, 1) from the top 53 bits; Marsaglia & Bray (1964), 'A
  convenient method for generating normal variables', SIAM Review 6(3): the
  polar method, u and v uniform on (-1, 1), accepted if 0 < s = u^2 + v^2 < 1,
  giving u f and then v f with f = sqrt(-2 ln s / s).
"""
import math

MASK = (1 << 64) - 1


def _splitmix64(state):
    state = (state + 0x9E3779B97F4A7C15) & MASK
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return state, z ^ (z >> 31)


def _rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & MASK


def normals(seed, count):
    """The first ``count`` standard normal draws of the generator seeded with ``seed``."""
    s, x = [], seed
    for _ in range(4):
        x, z = _splitmix64(x)
        s.append(z)

    def uniform():
        result = (_rotl((s[1] * 5) & MASK, 7) * 9) & MASK
        t = (s[1] << 17) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = _rotl(s[3], 45)
        return (result >> 11) * 2.0**-53

    out = []
    while len(out) < count:
        u, v = 2 * uniform() - 1, 2 * uniform() - 1
        r2 = u * u + v * v
        if 0 < r2 < 1:
            f = math.sqrt(-2 * math.log(r2) / r2)
            out += [u * f, v * f]
    return out[:count]
