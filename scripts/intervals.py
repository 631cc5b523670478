"""Student's t intervals for the readings' scripts, with fractional degrees of freedom.

t_975(df): the 97.5 % quantile of Student's t for any df > 0, by bisection on its CDF
(the regularized incomplete beta function, by its continued fraction).
seed_interval(values): the mean with Student's t 95 % interval over the values (the seeds).
welch(a, b): mean(a) - mean(b) with Welch's 95 % interval, Welch-Satterthwaite's df as it is
(not floored to a whole number).
"""
import math


def _betacf(a, b, x):
    qab, qap, qam = a + b, a + 1, a - 1
    c, d = 1.0, 1 - qab * x / qap
    d = 1 / (d if abs(d) > 1e-300 else 1e-300)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        for aa in (m * (b - m) * x / ((qam + m2) * (a + m2)), -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1 + aa * d
            d = 1 / (d if abs(d) > 1e-300 else 1e-300)
            c = 1 + aa / c
            c = c if abs(c) > 1e-300 else 1e-300
            h *= d * c
        if abs(d * c - 1) < 1e-15:
            break
    return h


def _betainc(a, b, x):
    if x <= 0 or x >= 1:
        return 0.0 if x <= 0 else 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(1 - x))
    if x < (a + 1) / (a + b + 2):
        return front * _betacf(a, b, x) / a
    return 1 - front * _betacf(b, a, 1 - x) / b


def t_cdf(t, df):
    tail = 0.5 * _betainc(df / 2, 0.5, df / (df + t * t))
    return 1 - tail if t > 0 else tail


def t_975(df):
    lo, hi = 0.0, 1000.0
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if t_cdf(mid, df) < 0.975 else (lo, mid)
    return (lo + hi) / 2


def mean(values):
    return sum(values) / len(values)


def seed_interval(values):
    n, m = len(values), mean(values)
    if n < 2:
        return m, None, None
    h = t_975(n - 1) * math.sqrt(sum((x - m) ** 2 for x in values) / (n - 1) / n)
    return m, m - h, m + h


def welch(a, b):
    va = sum((x - mean(a)) ** 2 for x in a) / (len(a) - 1) / len(a)
    vb = sum((x - mean(b)) ** 2 for x in b) / (len(b) - 1) / len(b)
    d = mean(a) - mean(b)
    if va + vb == 0:
        return d, d, d
    df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    h = t_975(df) * math.sqrt(va + vb)
    return d, d - h, d + h
