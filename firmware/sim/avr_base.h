/*
 * What the simavr harnesses of the autocharge_base firmware share: the ATmega328P registers the
 * motor driver model reads, the firmware's pinout (firmware/README.md) and the L298N reading.
 */
#ifndef AUTOCHARGE_AVR_BASE_H
#define AUTOCHARGE_AVR_BASE_H

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "avr_ioport.h"
#include "sim_avr.h"
#include "sim_elf.h"

#define F_CPU_HZ 16000000UL

/* ATmega328P data-space addresses of the registers the model reads. */
#define REG_PORTB 0x25
#define REG_PORTD 0x2B
#define REG_TCCR1A 0x80
#define REG_OCR1AL 0x88
#define REG_OCR1BL 0x8A
#define BIT_COM1A1 7
#define BIT_COM1B1 5

/* Pinout of the firmware (firmware/README.md). */
#define PB_ENA 1  /* D9  = OC1A, left PWM  */
#define PB_ENB 2  /* D10 = OC1B, right PWM */
#define PD_IN1 4  /* D4 */
#define PD_IN2 5  /* D5 */
#define PD_IN3 6  /* D6 */
#define PD_IN4 7  /* D7 */
#define PD_ENC_LEFT 2   /* D2 = INT0 */
#define PD_ENC_RIGHT 3  /* D3 = INT1 */

/* One L298N channel as the firmware sets it: duty 0..255 from the timer (or the plain pin level
 * when analogWrite() gave 0 or 255), direction +1 / -1 from the IN pins, 0 for IN1 == IN2
 * (coast or brake, both taken as 0 V). side 0 = left (ENA, IN1, IN2), 1 = right. */
static inline void avr_base_read_driver(avr_t *avr, int side, int *duty, int *dir)
{
	int com_bit = side ? BIT_COM1B1 : BIT_COM1A1;
	int ocr_reg = side ? REG_OCR1BL : REG_OCR1AL;
	int en_bit = side ? PB_ENB : PB_ENA;
	int in_a = side ? PD_IN3 : PD_IN1, in_b = side ? PD_IN4 : PD_IN2;
	uint8_t tccr1a = avr->data[REG_TCCR1A];
	uint8_t portb = avr->data[REG_PORTB];
	uint8_t portd = avr->data[REG_PORTD];
	if (tccr1a & (1 << com_bit))
		*duty = avr->data[ocr_reg];
	else
		*duty = (portb & (1 << en_bit)) ? 255 : 0;
	int a = (portd >> in_a) & 1, b = (portd >> in_b) & 1;
	*dir = (a && !b) ? 1 : ((!a && b) ? -1 : 0);
}

/* The sensors drive their lines: declare D2/D3 externally driven, or simavr lets the firmware's
 * pull-up (and every later PORTD write) force them high behind the model's back. */
static inline void avr_base_drive_encoder_pins(avr_t *avr, int level_left, int level_right)
{
	avr_ioport_external_t ext;
	memset(&ext, 0, sizeof(ext));
	ext.name = 'D';
	ext.mask = (1 << PD_ENC_LEFT) | (1 << PD_ENC_RIGHT);
	ext.value = (level_left << PD_ENC_LEFT) | (level_right << PD_ENC_RIGHT);
	avr_ioctl(avr, AVR_IOCTL_IOPORT_SET_EXTERNAL('D'), &ext);
}

/* simavr's own messages go to stderr: the harnesses' stdout carries their line protocols. */
static inline void avr_base_logger(avr_t *a, const int level, const char *format, va_list ap)
{
	if (!a || level <= a->log)
		vfprintf(stderr, format, ap);
}

/* The ATmega328P at 16 MHz with the firmware ELF at elf_path loaded, simavr's log on stderr;
 * NULL (and a message naming prog) when the ELF cannot be read. */
static inline avr_t *avr_base_make(const char *prog, const char *elf_path)
{
	avr_global_logger_set(avr_base_logger);
	elf_firmware_t fw;
	memset(&fw, 0, sizeof(fw));
	if (elf_read_firmware(elf_path, &fw) != 0) {
		fprintf(stderr, "%s: cannot read firmware %s\n", prog, elf_path);
		return NULL;
	}
	avr_t *avr = avr_make_mcu_by_name("atmega328p");
	if (!avr) {
		fprintf(stderr, "%s: simavr has no atmega328p\n", prog);
		return NULL;
	}
	avr_init(avr);
	avr->log = LOG_ERROR;
	avr_load_firmware(avr, &fw);
	avr->frequency = F_CPU_HZ;
	return avr;
}

#endif
