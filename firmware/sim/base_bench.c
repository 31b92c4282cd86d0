/*
 * base_bench: runs the autocharge_base firmware ELF unchanged on a simulated ATmega328P
 * (simavr, 16 MHz, paced to the wall clock), with its UART on a pty and a model of the
 * L298N + DC gear motor + wheel + LM393 slot encoder on each side.
 *
 *   base_bench [options] FIRMWARE.elf
 *
 * stdout, one line each, flushed:
 *   BENCH <key=value ...>     the model parameters, once
 *   PTY /dev/pts/N            the firmware's serial port (57600 baud), once
 *   STATE t=.. duty_l=.. dir_l=.. w_l=.. edges_l=.. duty_r=.. dir_r=.. w_r=.. edges_r=..
 *                             every 100 ms of simulated time (to --log FILE instead if given)
 *   DONE t=.. wall=..         at exit (SIGTERM, SIGINT or --duration)
 * t [s] simulated time; duty 0..255 on ENA/ENB; dir +1 forward, -1 reverse, 0 off or brake;
 * w [rad/s] true wheel speed (signed); edges = encoder edges generated since start (both edges,
 * unsigned: 2 * slots per revolution).
 *
 * Motor model per wheel (steady state of a DC motor with Coulomb friction, first-order lag):
 *   V     = (supply - drop) * duty / 255 * dir               L298N output [V]
 *   Vs    = R * (friction + load) / k                         voltage to break away [V]
 *   w_ss  = sign(V) * (|V| - Vs) / k  if |V| > Vs, else 0     [rad/s]
 *   dw/dt = (gain * w_ss - w) / tau
 * so the wheel stays still below duty 255 * Vs / (supply - drop): the thesis's motors started
 * only at PWM ~190-200 of 255 (thesis 6.1); the defaults give 195.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "avr_base.h"
#include "avr_ioport.h"
#include "sim_avr.h"
#include "sim_cycle_timers.h"
#include "sim_elf.h"
#include "uart_pty.h"

#define STEP_US 500         /* [us] model and pacing step */
#define REPORT_US 100000    /* [us] STATE line period */
#define MAX_LAG_S 0.02      /* [s] furthest the simulation falls behind the wall clock before the
                             * lag is given up (a stall pauses the MCU instead of a fast-forward) */

typedef struct {
	double supply;      /* [V] battery voltage at the L298N */
	double drop;        /* [V] L298N voltage drop */
	double k;           /* [V s/rad] = [N m/A] motor constant at the wheel (gear included) */
	double resistance;  /* [ohm] armature resistance */
	double friction;    /* [N m] Coulomb friction at the wheel (gearbox, rolling) */
	double load;        /* [N m] extra load torque at the wheel */
	double tau;         /* [s] speed time constant */
	double right_gain;  /* [-] right wheel speed / left wheel speed for the same command */
	int slots;          /* slots per disk revolution */
} model_params_t;

typedef struct {
	int duty;        /* 0..255 */
	int dir;         /* +1, -1, 0 */
	double w;        /* [rad/s] */
	double angle;    /* [rad] */
	long slot;       /* index of the slot/bar half the sensor sees */
	long edges;      /* edges generated */
	int level;       /* encoder output level */
	double gain;
	avr_irq_t *irq;  /* encoder pin */
} wheel_t;

static volatile sig_atomic_t stop_requested = 0;
static avr_t *avr = NULL;
static model_params_t P;
static wheel_t wheels[2];
static FILE *state_out = NULL;
static struct timespec wall_start;
static uint64_t step_count = 0;
static double duration = 0.0;  /* [s] 0 = until a signal */
static double lag_given_up = 0.0;  /* [s] wall time the bench fell behind and did not catch up */
/* static, not on main's stack: the pty thread still reads it while the process exits */
static uart_pty_t pty;

static void on_signal(int sig)
{
	(void)sig;
	stop_requested = 1;
}

static double wall_seconds(void)
{
	struct timespec now;
	clock_gettime(CLOCK_MONOTONIC, &now);
	return (double)(now.tv_sec - wall_start.tv_sec) + 1e-9 * (double)(now.tv_nsec - wall_start.tv_nsec);
}

static double sim_seconds(void)
{
	return (double)avr->cycle / (double)F_CPU_HZ;
}

static double start_voltage(void)
{
	return P.resistance * (P.friction + P.load) / P.k;
}

static void drive_encoder_pins(void)
{
	avr_base_drive_encoder_pins(avr, wheels[0].level, wheels[1].level);
}

static void step_wheel(wheel_t *w, double dt)
{
	double v = (P.supply - P.drop) * (double)w->duty / 255.0 * (double)w->dir;
	double vs = start_voltage();
	double w_ss = 0.0;
	if (v > vs)
		w_ss = (v - vs) / P.k;
	else if (v < -vs)
		w_ss = (v + vs) / P.k;
	w_ss *= w->gain;
	w->w += (w_ss - w->w) * (dt / P.tau);
	w->angle += w->w * dt;

	/* the sensor output flips at every slot edge: 2 * slots edges per revolution */
	long slot = (long)floor(w->angle * (double)P.slots / M_PI);
	if (slot != w->slot) {
		w->edges += labs(slot - w->slot);
		w->slot = slot;
		int level = (int)(slot & 1);
		if (level != w->level) {
			w->level = level;
			drive_encoder_pins();
			avr_raise_irq(w->irq, (uint32_t)level);
		}
	}
}

static void report(void)
{
	if (!state_out)
		return;
	fprintf(state_out,
	        "STATE t=%.3f duty_l=%d dir_l=%d w_l=%.4f edges_l=%ld "
	        "duty_r=%d dir_r=%d w_r=%.4f edges_r=%ld\n",
	        sim_seconds(), wheels[0].duty, wheels[0].dir, wheels[0].w, wheels[0].edges,
	        wheels[1].duty, wheels[1].dir, wheels[1].w, wheels[1].edges);
	fflush(state_out);
}

/* Every STEP_US of simulated time: drivers, motors, encoders; then wait for the wall clock. */
static avr_cycle_count_t on_step(avr_t *a, avr_cycle_count_t when, void *param)
{
	(void)param;
	double dt = STEP_US * 1e-6;
	for (int i = 0; i < 2; i++)
		avr_base_read_driver(avr, i, &wheels[i].duty, &wheels[i].dir);
	step_wheel(&wheels[0], dt);
	step_wheel(&wheels[1], dt);
	step_count++;
	if (step_count % (REPORT_US / STEP_US) == 0)
		report();

	/* Never race to catch up after a stall: running faster than the wall clock would shrink
	 * the firmware's 100 ms and 500 ms periods against the host's (spurious command timeouts,
	 * bunched messages). A stall pauses the simulated MCU, as the host sees a link hiccup. */
	double ahead = sim_seconds() - (wall_seconds() - lag_given_up);
	if (ahead > 0.001) {
		struct timespec ts = {0, (long)(ahead * 1e9)};
		nanosleep(&ts, NULL);
	} else if (ahead < -MAX_LAG_S) {
		lag_given_up -= ahead;
	}
	if (duration > 0.0 && sim_seconds() >= duration)
		stop_requested = 1;
	(void)a;
	return when + (avr_cycle_count_t)(STEP_US * (F_CPU_HZ / 1000000UL));
}

static void usage(FILE *f)
{
	fprintf(f,
	        "usage: base_bench [options] FIRMWARE.elf\n"
	        "  --supply V       battery voltage at the L298N [V] (default 4.8: 4 x 1.2 V NiMH)\n"
	        "  --drop V         L298N voltage drop [V] (default 2.0)\n"
	        "  --k K            motor constant at the wheel [V s/rad] (default 0.2)\n"
	        "  --resistance R   armature resistance [ohm] (default 7.5)\n"
	        "  --friction T     friction torque at the wheel [N m] (default 0.057)\n"
	        "  --load T         extra load torque at the wheel [N m] (default 0)\n"
	        "  --tau S          speed time constant [s] (default 0.15)\n"
	        "  --right-gain G   right/left speed ratio for one command [-] (default 1.0)\n"
	        "  --slots N        encoder disk slots per revolution (default 20)\n"
	        "  --duration S     stop after S simulated seconds (default: run until a signal)\n"
	        "  --log FILE       STATE lines to FILE instead of stdout\n");
}

static int parse_double(const char *s, double low, double high, double *out)
{
	char *end = NULL;
	errno = 0;
	double v = strtod(s, &end);
	if (errno || end == s || *end || !isfinite(v) || v < low || v > high)
		return -1;
	*out = v;
	return 0;
}

int main(int argc, char **argv)
{
	P.supply = 4.8;
	P.drop = 2.0;
	P.k = 0.2;
	P.resistance = 7.5;
	P.friction = 0.057;
	P.load = 0.0;
	P.tau = 0.15;
	P.right_gain = 1.0;
	P.slots = 20;
	const char *log_path = NULL;

	static const struct option opts[] = {
		{"supply", required_argument, 0, 's'},  {"drop", required_argument, 0, 'd'},
		{"k", required_argument, 0, 'k'},       {"resistance", required_argument, 0, 'r'},
		{"friction", required_argument, 0, 'f'}, {"load", required_argument, 0, 'l'},
		{"tau", required_argument, 0, 't'},     {"right-gain", required_argument, 0, 'g'},
		{"slots", required_argument, 0, 'n'},   {"duration", required_argument, 0, 'D'},
		{"log", required_argument, 0, 'L'},     {"help", no_argument, 0, 'h'},
		{0, 0, 0, 0}};
	int c, idx = 0;
	while ((c = getopt_long(argc, argv, "h", opts, &idx)) != -1) {
		int bad = 0;
		double slots = 0;
		switch (c) {
		case 's': bad = parse_double(optarg, 0.0, 48.0, &P.supply); break;
		case 'd': bad = parse_double(optarg, 0.0, 10.0, &P.drop); break;
		case 'k': bad = parse_double(optarg, 1e-4, 10.0, &P.k); break;
		case 'r': bad = parse_double(optarg, 1e-3, 1000.0, &P.resistance); break;
		case 'f': bad = parse_double(optarg, 0.0, 10.0, &P.friction); break;
		case 'l': bad = parse_double(optarg, 0.0, 10.0, &P.load); break;
		case 't': bad = parse_double(optarg, 1e-3, 10.0, &P.tau); break;
		case 'g': bad = parse_double(optarg, 0.0, 10.0, &P.right_gain); break;
		case 'n':
			bad = parse_double(optarg, 1, 1000, &slots);
			P.slots = (int)slots;
			bad = bad || slots != (double)P.slots;
			break;
		case 'D': bad = parse_double(optarg, 0.0, 1e6, &duration); break;
		case 'L': log_path = optarg; break;
		case 'h': usage(stdout); return 0;
		default: usage(stderr); return 2;
		}
		if (bad) {
			fprintf(stderr, "base_bench: bad value for --%s: %s\n", opts[idx].name, optarg);
			usage(stderr);
			return 2;
		}
	}
	if (optind != argc - 1) {
		usage(stderr);
		return 2;
	}
	const char *elf_path = argv[optind];

	setvbuf(stdout, NULL, _IOLBF, 0);
	state_out = stdout;
	if (log_path) {
		state_out = fopen(log_path, "w");
		if (!state_out) {
			fprintf(stderr, "base_bench: cannot open %s: %s\n", log_path, strerror(errno));
			return 1;
		}
		setvbuf(state_out, NULL, _IOLBF, 0);
	}

	struct sigaction sa;
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);

	avr = avr_base_make("base_bench", elf_path);
	if (!avr)
		return 1;

	/* uart_pty prints its own notes on stdout: send them to stderr. */
	fflush(stdout);
	int saved_stdout = dup(STDOUT_FILENO);
	dup2(STDERR_FILENO, STDOUT_FILENO);
	uart_pty_init(avr, &pty);
	uart_pty_connect(&pty, '0');
	fflush(stdout);
	dup2(saved_stdout, STDOUT_FILENO);
	close(saved_stdout);
	if (!pty.port[0].s) {
		fprintf(stderr, "base_bench: no pty\n");
		return 1;
	}

	memset(wheels, 0, sizeof(wheels));
	wheels[0].gain = 1.0;
	wheels[1].gain = P.right_gain;
	wheels[0].irq = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), PD_ENC_LEFT);
	wheels[1].irq = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), PD_ENC_RIGHT);
	drive_encoder_pins();
	for (int i = 0; i < 2; i++)
		avr_raise_irq(wheels[i].irq, 0);

	double vmax = P.supply - P.drop;
	double dead = vmax > 0 ? 255.0 * start_voltage() / vmax : INFINITY;
	double wmax = vmax > start_voltage() ? (vmax - start_voltage()) / P.k : 0.0;
	printf("BENCH mcu=atmega328p f_cpu=%lu baud=57600 supply=%.3f drop=%.3f k=%.4f resistance=%.3f "
	       "friction=%.4f load=%.4f tau=%.3f right_gain=%.3f slots=%d edges_per_rev=%d "
	       "deadband_pwm=%.1f w_max=%.3f\n",
	       F_CPU_HZ, P.supply, P.drop, P.k, P.resistance, P.friction, P.load, P.tau, P.right_gain,
	       P.slots, 2 * P.slots, dead, wmax);
	printf("PTY %s\n", pty.port[0].slavename);
	fflush(stdout);

	clock_gettime(CLOCK_MONOTONIC, &wall_start);
	avr_cycle_timer_register_usec(avr, STEP_US, on_step, NULL);

	int state = cpu_Running;
	while (!stop_requested) {
		state = avr_run(avr);
		if (state == cpu_Done || state == cpu_Crashed)
			break;
	}
	printf("DONE t=%.3f wall=%.3f state=%s\n", sim_seconds(), wall_seconds(),
	       state == cpu_Crashed ? "crashed" : (state == cpu_Done ? "done" : "stopped"));
	fflush(stdout);
	if (state_out && state_out != stdout)
		fclose(state_out);
	/* the pty thread and its fds end with the process */
	return state == cpu_Crashed ? 1 : 0;
}
