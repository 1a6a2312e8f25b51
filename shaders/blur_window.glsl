// A sliding window for the unsharp mask's Gaussian, one run of RUN pixels
// per invocation along the blur axis. Loading a pixel once per run instead
// of once per tap is what makes the blur cheap where every load is a
// gather (lavapipe). The window holds 2 * MAX_RADIUS + 1 values in
// registers: every index is a constant once the fixed-count loops are
// unrolled, which is why no loop here runs more than 32 times (lavapipe's
// unrolling limit; past it the window spills to per-lane scratch memory,
// and the blur costs three times as much). Taps past the radius R have
// weight 0, which adds exactly 0, so the sums are those of
// shaders/enhance_blur.comp, in the same order.
//
// The includer defines RUN and at most one of RADIUS_3, _6, _9 and _12
// (none: MAX_RADIUS 16), and declares `float load_at(int k)`, the value k
// pixels along the run from its first pixel (clamped to the image). The
// smallest window that holds the blur is the fastest: the window is most of
// the registers an invocation uses.
#if defined(RADIUS_3)
#define MAX_RADIUS 3
#elif defined(RADIUS_6)
#define MAX_RADIUS 6
#elif defined(RADIUS_9)
#define MAX_RADIUS 9
#elif defined(RADIUS_12)
#define MAX_RADIUS 12
#else
#define MAX_RADIUS 16
#endif
#define WINDOW (2 * MAX_RADIUS + 1)

// g[k] for k = 0..MAX_RADIUS, computed as enhance_blur.comp does per pixel;
// returns their sum over -R..R.
float gaussian_weights(float sigma, int radius, out float g[MAX_RADIUS + 1]) {
    float c = -1.0 / (2.0 * sigma * sigma);
    float gk = 1.0;
    float step_ratio = exp(c);
    float ratio_ratio = exp(2.0 * c);
    float weight = 1.0;
    g[0] = 1.0;
    for (int k = 1; k <= MAX_RADIUS; k++) {
        if (k <= radius) {
            gk *= step_ratio;
            step_ratio *= ratio_ratio;
            weight += 2.0 * gk;
            g[k] = gk;
        } else {
            g[k] = 0.0;
        }
    }
    return weight;
}

// The blurred centre of the window.
float window_sum(float win[WINDOW], float g[MAX_RADIUS + 1], float weight) {
    float sum = win[MAX_RADIUS];
    for (int k = 1; k <= MAX_RADIUS; k++) {
        sum += g[k] * (win[MAX_RADIUS + k] + win[MAX_RADIUS - k]);
    }
    return sum / weight;
}

// Moves the window one pixel on, taking `next` in at the far end.
void window_shift(inout float win[WINDOW], float next) {
    for (int j = 0; j + 1 < WINDOW; j++) {
        win[j] = win[j + 1];
    }
    win[WINDOW - 1] = next;
}

// Fills the window so that one more shift centres it on pixel 0 of the
// run: pixels -MAX_RADIUS .. MAX_RADIUS - 1. Those before -radius have
// weight 0 and are not loaded.
void window_start(out float win[WINDOW], int radius) {
    for (int k = -2 * MAX_RADIUS; k < 0; k++) {
        window_shift(win, (k + MAX_RADIUS >= -radius) ? load_at(k + MAX_RADIUS) : 0.0);
    }
}
