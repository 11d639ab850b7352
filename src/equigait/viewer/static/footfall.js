// Footfall diagram: one row per hoof in walk order, a stance bar from its touchdown phase (relative
// to the left hind) for its duty factor, wrapping round the cycle; a cursor marks the current phase.

export const HOOF_ROWS = ["LH", "LF", "RH", "RF"];

/** Stance intervals [start, end) within [0, 1) for a touchdown phase and duty factor. */
export function stanceIntervals(phase, duty) {
  const start = ((phase % 1) + 1) % 1;
  const end = start + Math.min(Math.max(duty, 0), 1);
  return end <= 1 ? [[start, end]] : [[start, 1], [0, end - 1]];
}

export function drawFootfall(canvas, horse, cursorPhase) {
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height, left = 28, top = 6, bottom = 16;
  const rowH = (h - top - bottom) / HOOF_ROWS.length;
  ctx.clearRect(0, 0, w, h);
  ctx.font = "11px system-ui, sans-serif";
  ctx.textBaseline = "middle";
  const duty = (horse && horse.duty_factors) || {};
  const phases = (horse && horse.footfall_phases) || {};
  HOOF_ROWS.forEach((hoof, r) => {
    const y = top + r * rowH;
    ctx.fillStyle = "#333";
    ctx.fillText(hoof, 4, y + rowH / 2);
    ctx.fillStyle = "#eef";
    ctx.fillRect(left, y + 2, w - left - 4, rowH - 4);
    if (hoof in duty && hoof in phases) {
      ctx.fillStyle = hoof.endsWith("H") ? "#6a4a2a" : "#2a5a8a";
      for (const [a, b] of stanceIntervals(phases[hoof], duty[hoof])) {
        ctx.fillRect(left + a * (w - left - 4), y + 3, (b - a) * (w - left - 4), rowH - 6);
      }
    }
  });
  ctx.fillStyle = "#555";
  for (const q of [0, 0.25, 0.5, 0.75, 1]) {
    const x = left + q * (w - left - 4);
    ctx.fillText(String(q), Math.min(x - 6, w - 16), h - bottom / 2);
  }
  if (Number.isFinite(cursorPhase)) {
    const x = left + (((cursorPhase % 1) + 1) % 1) * (w - left - 4);
    ctx.strokeStyle = "#d22";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x, top);
    ctx.lineTo(x, h - bottom);
    ctx.stroke();
  }
}
