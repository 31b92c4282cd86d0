/*
 * base_cosim: runs the autocharge_base firmware ELF unchanged on a simulated ATmega328P
 * (simavr, 16 MHz) as a lockstep co-simulation slave: it advances the MCU only when told, to the
 * cycle it is told, so the firmware's clock is the simulation's clock (no wall-clock pacing, no
 * free-running thread). The caller (autocharge.sim.firmware_drive) owns the physics, the motor
 * model, the encoder discs and the serial line to the host.
 *
 *   base_cosim FIRMWARE.elf
 *
 * Line protocol, stdin -> stdout (one reply line per STEP, flushed):
 *   RX <hex>          bytes for the firmware's UART RX, delivered one per character time
 *                     (10 bits at 57600 baud) from the current cycle on, after those queued
 *   STEP <cycle> <adc0_mV> <n_left> <cycle>... <n_right> <cycle>...
 *                     run the MCU up to <cycle> (absolute, 16 MHz cycles since reset); A0 reads
 *                     <adc0_mV> [mV]; the left / right encoder pin (D2 / D3) toggles at each of
 *                     the listed cycles (ascending, within the step)
 *     -> OUT <cycle> <duty_l> <dir_l> <duty_r> <dir_r> <tx>
 *                     the L298N inputs at the end of the step (duty 0..255, dir +1 / -1 / 0) and
 *                     the bytes the firmware sent on its UART TX during the step (hex, "-": none)
 *   QUIT              exit
 * On start it prints "COSIM f_cpu=16000000 baud=57600". Errors: "ERR <text>" and exit 1
 * (bad line, MCU crashed).
 */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avr_adc.h"
#include "avr_base.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"

#define BAUD 57600
#define CYCLES_PER_CHAR ((double)F_CPU_HZ * 10.0 / BAUD) /* start + 8 data + stop bits */
#define QUEUE_MAX 65536
#define LINE_MAX_LEN (1 << 20)

static avr_t *avr;
static uint8_t rx_queue[QUEUE_MAX];  /* bytes waiting for the firmware's RX */
static size_t rx_head, rx_len;
static double rx_next;               /* [cycles] when the next byte may arrive */
static int rx_xoff;                  /* the UART's input FIFO is full */
static uint8_t tx_buf[QUEUE_MAX];    /* bytes the firmware sent during this step */
static size_t tx_len;
static int level[2];
static avr_irq_t *uart_in, *adc0;

static void on_tx(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	(void)param;
	if (tx_len < QUEUE_MAX)
		tx_buf[tx_len++] = (uint8_t)value;
}

static void on_xon(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	(void)value;
	(void)param;
	rx_xoff = 0;
}

static void on_xoff(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	(void)value;
	(void)param;
	rx_xoff = 1;
}

static void fail(const char *what)
{
	printf("ERR %s\n", what);
	fflush(stdout);
	exit(1);
}

static int hexval(int c)
{
	if (c >= '0' && c <= '9')
		return c - '0';
	if (c >= 'a' && c <= 'f')
		return c - 'a' + 10;
	if (c >= 'A' && c <= 'F')
		return c - 'A' + 10;
	return -1;
}

static void queue_rx(const char *hex)
{
	if (rx_len == 0 && rx_next < (double)avr->cycle)
		rx_next = (double)avr->cycle;
	for (; hex[0] && hex[0] != '\n'; hex += 2) {
		int hi = hexval(hex[0]), lo = hex[1] ? hexval(hex[1]) : -1;
		if (hi < 0 || lo < 0)
			fail("RX: bad hex");
		if (rx_len == QUEUE_MAX)
			fail("RX: queue full");
		rx_queue[(rx_head + rx_len++) % QUEUE_MAX] = (uint8_t)(hi << 4 | lo);
	}
}

/* Parses "<n> <cycle>..." from *s into edges (at most max); returns n. */
static long parse_edges(char **s, uint64_t *edges, long max)
{
	char *end;
	long n = strtol(*s, &end, 10);
	if (end == *s || n < 0 || n > max)
		fail("STEP: bad edge count");
	*s = end;
	for (long i = 0; i < n; i++) {
		edges[i] = strtoull(*s, &end, 10);
		if (end == *s)
			fail("STEP: bad edge cycle");
		*s = end;
	}
	return n;
}

static void step(char *args)
{
	static uint64_t edges[2][4096];
	char *end;
	uint64_t target = strtoull(args, &end, 10);
	if (end == args || target < avr->cycle)
		fail("STEP: bad target cycle");
	args = end;
	long mv = strtol(args, &end, 10);
	if (end == args || mv < 0 || mv > 5500)
		fail("STEP: bad ADC0 millivolts");
	args = end;
	long n[2], next[2] = {0, 0};
	n[0] = parse_edges(&args, edges[0], 4096);
	n[1] = parse_edges(&args, edges[1], 4096);
	avr_raise_irq(adc0, (uint32_t)mv);

	tx_len = 0;
	while (avr->cycle < target) {
		int changed = 0;
		for (int i = 0; i < 2; i++)
			while (next[i] < n[i] && edges[i][next[i]] <= avr->cycle) {
				level[i] ^= 1;
				next[i]++;
				changed = 1;
			}
		if (changed) {
			avr_base_drive_encoder_pins(avr, level[0], level[1]);
			avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), PD_ENC_LEFT), level[0]);
			avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), PD_ENC_RIGHT), level[1]);
		}
		if (rx_len && !rx_xoff && (double)avr->cycle >= rx_next) {
			uint8_t b = rx_queue[rx_head];
			rx_head = (rx_head + 1) % QUEUE_MAX;
			rx_len--;
			rx_next += CYCLES_PER_CHAR;
			avr_raise_irq(uart_in, b);
		}
		int state = avr_run(avr);
		if (state == cpu_Crashed || state == cpu_Done)
			fail("MCU stopped");
	}
	int duty[2], dir[2];
	for (int i = 0; i < 2; i++)
		avr_base_read_driver(avr, i, &duty[i], &dir[i]);
	printf("OUT %llu %d %d %d %d ", (unsigned long long)avr->cycle, duty[0], dir[0], duty[1], dir[1]);
	if (!tx_len)
		putchar('-');
	for (size_t i = 0; i < tx_len; i++)
		printf("%02x", tx_buf[i]);
	putchar('\n');
	fflush(stdout);
}

int main(int argc, char **argv)
{
	if (argc != 2) {
		fprintf(stderr, "usage: base_cosim FIRMWARE.elf\n");
		return 2;
	}
	avr = avr_base_make("base_cosim", argv[1]);
	if (!avr)
		return 1;
	avr->vcc = avr->avcc = avr->aref = 5000;  /* [mV] the UNO's 5 V rail: analogRead's reference */

	/* no console echo, and no sleeping in simavr while the firmware polls an empty UART: the
	 * MCU's time is the caller's, a wall-clock sleep would only slow the run */
	uint32_t flags = 0;
	avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
	flags &= ~(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
	avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
	uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_tx, NULL);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_xon, NULL);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_xoff, NULL);
	adc0 = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0);
	avr_base_drive_encoder_pins(avr, 0, 0);

	printf("COSIM f_cpu=%lu baud=%d\n", F_CPU_HZ, BAUD);
	fflush(stdout);
	char *line = malloc(LINE_MAX_LEN);
	if (!line)
		fail("out of memory");
	while (fgets(line, LINE_MAX_LEN, stdin)) {
		if (!strncmp(line, "STEP ", 5))
			step(line + 5);
		else if (!strncmp(line, "RX ", 3))
			queue_rx(line + 3);
		else if (!strncmp(line, "QUIT", 4))
			break;
		else
			fail("unknown command");
	}
	free(line);
	return 0;
}
