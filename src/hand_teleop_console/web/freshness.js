/**
 * Age of each data source (each camera, /joint_states, /teleop/status, /SModelRobotInput): a source
 * is stale before its first message and whenever its newest one is older than its timeout
 * (config/console.yaml *_timeout). Every CHECK_MS each source's view is told (ageS, stale) so it
 * can show the age and grey itself out; state.sources[key] keeps {stale, ageMs, lastAt, staleAt,
 * checkGapMs, maxGapMs} (page clock, ms) for tests and debugging. A source is marked stale at the
 * first check after its timeout, so at most checkGapMs (the time since the check before, CHECK_MS
 * unless the page's main thread was busy) after it.
 */
import { state, guard } from './state.js';

const CHECK_MS = 100;

export class Freshness {
  constructor() {
    this.sources = new Map();   // key -> {timeoutMs, lastAt, stale, view}
    this.lastCheck = performance.now();
    setInterval(guard('freshness', () => this.check()), CHECK_MS);
  }

  /** view(ageS or null before the first message, stale) is called on every check and change. */
  add(key, timeoutMs, view) {
    const src = { timeoutMs, lastAt: null, stale: true, view: guard(`freshness view ${key}`, view) };
    this.sources.set(key, src);
    state.sources[key] = { stale: true, ageMs: null, lastAt: null, staleAt: null, freshAt: null, timeoutMs,
      checkGapMs: null, maxGapMs: 0 };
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
    if (src.stale) this._update(key, src, now, 0);
  }

  isStale(key) {
    const src = this.sources.get(key);
    return !src || src.stale;
  }

  check() {
    const now = performance.now();
    const gap = now - this.lastCheck;
    this.lastCheck = now;
    for (const [key, src] of this.sources) this._update(key, src, now, gap);
  }

  _update(key, src, now, gap) {
    const ageMs = src.lastAt === null ? null : now - src.lastAt;
    const stale = ageMs === null || ageMs > src.timeoutMs;
    const s = state.sources[key];
    if (stale !== src.stale) {
      src.stale = stale;
      s.stale = stale;
      if (stale) {
        s.staleAt = now;
        s.checkGapMs = gap;
      } else {
        s.freshAt = now;
      }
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
