/**
 * Age of each data source (each camera, /joint_states, /teleop/status, /SModelRobotInput): a source
 * is stale before its first message and whenever its newest one is older than its timeout
 * (config/console.yaml *_timeout). Every CHECK_MS each source's view is told (ageS, stale) so it
 * can show the age and grey itself out; state.sources[key] keeps {stale, ageMs, lastAt, staleAt,
 * maxGapMs} (page clock, ms) for tests and debugging.
 */
import { state, guard } from './state.js';

const CHECK_MS = 100;

export class Freshness {
  constructor() {
    this.sources = new Map();   // key -> {timeoutMs, lastAt, stale, view}
    setInterval(guard('freshness', () => this.check()), CHECK_MS);
  }

  /** view(ageS or null before the first message, stale) is called on every check and change. */
  add(key, timeoutMs, view) {
    const src = { timeoutMs, lastAt: null, stale: true, view: guard(`freshness view ${key}`, view) };
    this.sources.set(key, src);
    state.sources[key] = { stale: true, ageMs: null, lastAt: null, staleAt: null, freshAt: null, timeoutMs,
      maxGapMs: 0 };
    src.view(null, true);
  }

  /** A message of `key` arrived now. */
  seen(key) {
    const src = this.sources.get(key);
    if (!src) return;
    const now = performance.now();
    const s = state.sources[key];
    if (src.lastAt !== null) s.maxGapMs = Math.max(s.maxGapMs, now - src.lastAt);
    src.lastAt = now;
    s.lastAt = now;
    if (src.stale) this._update(key, src, now);
  }

  isStale(key) {
    const src = this.sources.get(key);
    return !src || src.stale;
  }

  check() {
    const now = performance.now();
    for (const [key, src] of this.sources) this._update(key, src, now);
  }

  _update(key, src, now) {
    const ageMs = src.lastAt === null ? null : now - src.lastAt;
    const stale = ageMs === null || ageMs > src.timeoutMs;
    const s = state.sources[key];
    if (stale !== src.stale) {
      src.stale = stale;
      s.stale = stale;
      if (stale) s.staleAt = now; else s.freshAt = now;
    }
    s.ageMs = ageMs;
    src.view(ageMs === null ? null : ageMs / 1000, stale);
  }
}

/** "120 ms" / "3.4 s" / "never". */
export function ageText(ageS) {
  if (ageS === null) return 'never';
  return ageS < 1 ? `${(ageS * 1000).toFixed(0)} ms` : `${ageS.toFixed(1)} s`;
}
