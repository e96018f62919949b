/**
 * The three remote-site camera displays: one <img class="camera" data-topic=...> per
 * sensor_msgs/CompressedImage topic, its src replaced by each frame as a data: URL (rosbridge JSON
 * carries the uint8[] data base64-encoded). Subscribed with a throttle and queue_length 1, so a slow
 * page gets the newest frame instead of a backlog. Each display shows its frame rate and the age of
 * its image; an image older than timeoutMs is greyed out and marked STALE (freshness.js).
 */
import { state, setText } from './state.js';
import { ageText } from './freshness.js';

export function setupCameras(container, topics, bridge, throttleMs, freshness, timeoutMs) {
  const shown = {};
  topics.forEach((topic, i) => {
    const fig = document.createElement('figure');
    const img = document.createElement('img');
    img.className = 'camera';
    img.dataset.topic = topic;
    img.alt = `camera ${i + 1} (${topic})`;
    const cap = document.createElement('figcaption');
    const name = document.createElement('span');
    name.textContent = topic;
    const rate = document.createElement('span');
    rate.id = `camera-rate-${i}`;
    rate.textContent = 'no frames yet';
    const age = document.createElement('span');
    age.id = `camera-age-${i}`;
    cap.append(name, rate, age);
    const mark = document.createElement('div');
    mark.className = 'stale-mark';
    fig.append(img, mark, cap);
    container.append(fig);
    state.frames[topic] = 0;
    shown[topic] = 0;
    bridge.subscribe(topic, 'sensor_msgs/CompressedImage', { throttle_rate: throttleMs, queue_length: 1 }, (msg) => {
      const format = String(msg.format || '').toLowerCase();
      const mime = format.includes('png') ? 'image/png' : 'image/jpeg';
      if (typeof msg.data !== 'string' || !msg.data) return;
      img.src = `data:${mime};base64,${msg.data}`;
      state.frames[topic] += 1;
      freshness.seen(topic);
    });
    freshness.add(topic, timeoutMs, (age, stale) => {
      fig.dataset.stale = String(stale);
      mark.textContent = age === null ? 'NO FRAMES YET' : `STALE \u00b7 ${ageText(age)} old`;
      setText(`camera-age-${i}`, age === null ? '' : ageText(age), stale ? 'err' : '');
    });
  });
  // Frame rate per display, once a second.
  setInterval(() => {
    topics.forEach((topic, i) => {
      const n = state.frames[topic] - shown[topic];
      shown[topic] = state.frames[topic];
      if (state.frames[topic] > 0) setText(`camera-rate-${i}`, n > 0 ? `${n} fps` : 'no new frames');
    });
  }, 1000);
}
