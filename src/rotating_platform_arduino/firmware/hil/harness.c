/* simavr hardware-in-the-loop harness for the platform firmware (test tool; links GPLv3 libsimavr).
 *   simavr_harness --elf FW.elf [--link PATH] [--ctl FIFO] [--status FILE] [--free | --realtime true|false] [--seconds S]
 *                  [--speed X] [--servo-id N] [--start-raw R]
 * Runs an ATmega2560 at 16 MHz, USART0 on a pty (printed as "uart0: /dev/pts/N", symlinked at
 * --link), and the AX-12A emulator inside the harness on USART1 with the direction pin D22 (PA0).
 * Throttled to X times real time (--speed, default 1) unless --free (or --realtime false).
 * Commands, one per line, on the --ctl FIFO:
 *   silent 1|0   the servo stops / resumes answering      reset   reset the AVR (like DTR)
 *   quit         stop
 * --status FILE is rewritten (atomically) every 100 ms with key=value lines: times, speed and the
 * emulator's counters; it stays after --seconds or "quit" and is removed on SIGINT/SIGTERM.
 * SIGINT/SIGTERM: remove the link, FIFO and status file and _exit (uart_pty_stop would hang). */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "uart_pty.h"

#include "ax12_emulator.h"

#define F_CPU_HZ 16000000
#define HOUSEKEEPING_PERIOD_S 0.0005   /* simulated s between throttle checks */
#define STATUS_PERIOD_S 0.1
#define THROTTLE_SLACK_S 0.002

static volatile sig_atomic_t g_stop = 0;

/* The AVR's idle sleep costs no wall time here: the real-time throttle below paces the run. */
static unsigned long g_sleeps = 0;
static void sleep_free(avr_t *avr, avr_cycle_count_t how_long) { (void)avr; (void)how_long; g_sleeps++; }
static void on_signal(int sig) { (void)sig; g_stop = 1; }

typedef struct options_t {
  const char *elf, *link, *ctl, *status;
  int free_run, servo_id, start_raw;
  double seconds, speed;
} options_t;

static double wall_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int parse_args(int argc, char **argv, options_t *o) {
  memset(o, 0, sizeof(*o));
  o->servo_id = 1;
  o->start_raw = 512;
  o->speed = 1.0;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--free")) { o->free_run = 1; continue; }
    if (strstr(a, ":=")) continue;  /* roslaunch's __name:= / __log:= remappings */
    if (!v) { fprintf(stderr, "harness: %s needs a value\n", a); return -1; }
    if (!strcmp(a, "--elf")) o->elf = v;
    else if (!strcmp(a, "--link")) o->link = v;
    else if (!strcmp(a, "--ctl")) o->ctl = v;
    else if (!strcmp(a, "--status")) o->status = v;
    else if (!strcmp(a, "--seconds")) o->seconds = atof(v);
    else if (!strcmp(a, "--speed")) o->speed = atof(v);
    else if (!strcmp(a, "--realtime")) o->free_run = !(strcmp(v, "true") == 0 || strcmp(v, "1") == 0);
    else if (!strcmp(a, "--servo-id")) o->servo_id = atoi(v);
    else if (!strcmp(a, "--start-raw")) o->start_raw = atoi(v);
    else { fprintf(stderr, "harness: unknown option %s\n", a); return -1; }
    ++i;
  }
  if (!o->elf) { fprintf(stderr, "harness: --elf FW.elf is required\n"); return -1; }
  if (!(o->speed > 0)) { fprintf(stderr, "harness: --speed must be > 0\n"); return -1; }
  return 0;
}

static void no_poll_sleep(avr_t *avr, char uart) {
  uint32_t f = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS(uart), &f);
  f &= ~(AVR_UART_FLAG_POLL_SLEEP | AVR_UART_FLAG_STDIO);  /* no 1 us idle sleeps, no console echo */
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS(uart), &f);
}

static void write_status(const options_t *o, avr_t *avr, ax12_emulator_t *e, const char *pty, double sim,
                         double wall) {
  if (!o->status) return;
  char tmp[512];
  snprintf(tmp, sizeof(tmp), "%s.tmp", o->status);
  FILE *f = fopen(tmp, "w");
  if (!f) return;
  ax12_counters_t *c = &e->count;
  fprintf(f, "uart0=%s\nsim_time_s=%.6f\nwall_time_s=%.6f\nspeed=%.4f\n", pty, sim, wall, wall > 0 ? sim / wall : 0);
  fprintf(f, "position_raw=%.2f\ngoal_raw=%d\nmoving_speed=%d\nsilent=%d\n", ax12_position(e),
          e->table[30] | (e->table[31] << 8), e->table[32] | (e->table[33] << 8), e->silent);
  fprintf(f, "packets=%u\nchecksum_errors=%u\nreplies=%u\nearly_switches=%u\nbytes_while_rx=%u\n", c->packets,
          c->checksum_errors, c->replies, c->early_switches, c->bytes_while_rx);
  fprintf(f, "reply_collisions=%u\ngoal_writes=%u\nrange_errors=%u\nmin_goal_raw=%d\nmax_goal_raw=%d\n",
          c->reply_collisions, c->goal_writes, c->range_errors, c->min_goal_raw, c->max_goal_raw);
  fprintf(f, "avr_state=%d\nidle_sleeps=%lu\n", avr->state, g_sleeps);
  fclose(f);
  rename(tmp, o->status);
}

/* Reads whatever commands wait on the control FIFO; returns 1 on "quit". */
static int read_commands(int fd, avr_t *avr, ax12_emulator_t *e) {
  static char line[256];
  static size_t used = 0;
  if (fd < 0) return 0;
  ssize_t n = read(fd, line + used, sizeof(line) - 1 - used);
  if (n <= 0) return 0;
  used += (size_t)n;
  line[used] = 0;
  char *nl;
  while ((nl = strchr(line, '\n')) != NULL) {
    *nl = 0;
    if (!strncmp(line, "silent ", 7)) e->silent = atoi(line + 7) != 0;
    else if (!strcmp(line, "reset")) avr_reset(avr);
    else if (!strcmp(line, "quit")) return 1;
    else fprintf(stderr, "harness: unknown command '%s'\n", line);
    size_t rest = used - (size_t)(nl + 1 - line);
    memmove(line, nl + 1, rest);
    used = rest;
    line[used] = 0;
  }
  if (used >= sizeof(line) - 1) used = 0;
  return 0;
}

static int open_ctl(const char *path) {
  if (!path) return -1;
  unlink(path);
  if (mkfifo(path, 0600) != 0) { perror("harness: mkfifo"); return -1; }
  int fd = open(path, O_RDWR | O_NONBLOCK);  /* RDWR: never sees EOF when writers come and go */
  if (fd < 0) perror("harness: open ctl");
  return fd;
}

int main(int argc, char **argv) {
  options_t o;
  if (parse_args(argc, argv, &o) != 0) return 2;
  prctl(PR_SET_PDEATHSIG, SIGTERM);  /* never outlive the test or launch that started us */
  elf_firmware_t fw;
  memset(&fw, 0, sizeof(fw));
  if (elf_read_firmware(o.elf, &fw) != 0) { fprintf(stderr, "harness: cannot read %s\n", o.elf); return 1; }
  strcpy(fw.mmcu, "atmega2560");
  fw.frequency = F_CPU_HZ;
  avr_t *avr = avr_make_mcu_by_name(fw.mmcu);
  if (!avr) { fprintf(stderr, "harness: no atmega2560 in libsimavr\n"); return 1; }
  avr_init(avr);
  avr_load_firmware(avr, &fw);
  avr->frequency = F_CPU_HZ;
  avr->sleep = sleep_free;
  no_poll_sleep(avr, '0');
  no_poll_sleep(avr, '1');

  static uart_pty_t pty;
  uart_pty_init(avr, &pty);
  uart_pty_connect(&pty, '0');
  static ax12_emulator_t servo;
  ax12_init(&servo, avr, '1', 'A', 0, (uint8_t)o.servo_id, (uint16_t)o.start_raw);

  const char *pty_path = pty.port[0].slavename;
  if (o.link) {
    unlink(o.link);
    if (symlink(pty_path, o.link) != 0) perror("harness: symlink");
  }
  int ctl = open_ctl(o.ctl);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  printf("uart0: %s\n", pty_path);
  fflush(stdout);

  double start = wall_s(), next_status = 0;
  int rc = 0;
  const avr_cycle_count_t hk_cycles = (avr_cycle_count_t)(HOUSEKEEPING_PERIOD_S * F_CPU_HZ);
  avr_cycle_count_t next_hk = 0;
  while (!g_stop) {
    int state = avr_run(avr);
    if (state == cpu_Done || state == cpu_Crashed) { fprintf(stderr, "harness: AVR stopped (%d)\n", state); rc = 1; break; }
    if (avr->cycle < next_hk) continue;  /* by simulated time: an idle-sleep step can span 1 ms */
    next_hk = avr->cycle + hk_cycles;
    double sim = (double)avr->cycle / F_CPU_HZ, wall = wall_s() - start;
    if (!o.free_run && sim > (wall + THROTTLE_SLACK_S) * o.speed) usleep((useconds_t)((sim / o.speed - wall) * 1e6));
    if (wall >= next_status) {
      next_status = wall + STATUS_PERIOD_S;
      write_status(&o, avr, &servo, pty_path, sim, wall);
      if (read_commands(ctl, avr, &servo)) break;
    }
    if (o.seconds > 0 && sim >= o.seconds) break;
  }
  if (g_stop && o.status) unlink(o.status);  /* stopped by roslaunch: leave nothing in /tmp */
  else write_status(&o, avr, &servo, pty_path, (double)avr->cycle / F_CPU_HZ, wall_s() - start);
  if (o.link) unlink(o.link);
  if (o.ctl) unlink(o.ctl);
  char target[128];
  ssize_t n = readlink("/tmp/simavr-uart0", target, sizeof(target) - 1);  /* uart_pty_connect's own link */
  if (n > 0) {
    target[n] = 0;
    if (!strcmp(target, pty_path)) unlink("/tmp/simavr-uart0");
  }
  fflush(stdout);
  _exit(rc);
}
