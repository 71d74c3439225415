// The axis ticks both pages (a run's, a sweep's) draw (docs/view.md, "Ticks"): 3 to 7
// labelled ticks at multiples of a step of 1, 2, 2.5 or 5 times a power of ten, labelled
// with just the digits the step needs, so that no two labels read alike.
"use strict";
const axis = (function () {
  const MULTIPLES = [1, 2, 5, 2.5];

  /** The ticks of [low, high]: {values, labels, step}. */
  function ticks(low, high) {
    if (!(high > low)) {
      const middle = Number.isFinite(low) ? low : 0;
      const half = Math.max(Math.abs(middle) * 0.05, 0.5);
      [low, high] = [middle - half, middle + half];
    }
    const top = Math.floor(Math.log10(high - low));
    let best = null;
    for (let power = top - 2; power <= top + 1; power++) {
      MULTIPLES.forEach((multiple, rank) => {
        const step = multiple * 10 ** power;
        const first = Math.ceil(low / step - 1e-9);
        const last = Math.floor(high / step + 1e-9);
        const count = last - first + 1;
        // Closest to 5 ticks; 2.5 (one more digit) only when nothing else fits.
        const score = Math.abs(count - 5) + (rank === 3 ? 3 : 0);
        if (count >= 3 && count <= 7 && (best === null || score < best.score)) {
          best = { score, step, first, last, multiple, power };
        }
      });
    }
    const values = [];
    for (let i = best.first; i <= best.last; i++) values.push(Number((i * best.step).toPrecision(12)) || 0);
    const digits = best.power - (best.multiple === 2.5 ? 1 : 0);
    return { values, labels: values.map((v) => label(v, digits, values)), step: best.step };
  }

  /** A tick's label: fixed digits down to 10^digits, or powers of ten for the tiny and the huge. */
  function label(value, digits, values) {
    if (value === 0) return "0";
    const largest = Math.max(...values.map(Math.abs));
    if (digits < -4 || largest >= 1e6) {
      return value.toExponential(Math.max(0, Math.floor(Math.log10(largest)) - digits));
    }
    return value.toFixed(Math.max(0, -digits));
  }

  return { ticks };
})();
