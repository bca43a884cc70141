/* The self-extracting stub ahead of the packed intro, in x86-64 assembly (GNU as, built by
 * sandbox/release/stub.py with stub.ld): it decodes the payload that follows it in the file
 * with model.h's model, instruction for instruction what decode.h's C computes (the encoder
 * and the Windows stub run that C; tests/unit/test_stub_asm.py holds the two to the same
 * bytes), undoes the x86 filter, checks the FNV-1a of the result, and runs it from memory:
 * memfd_create + execveat, so nothing is written to a path anyone could plant a symlink or a
 * file at, and nothing is left behind however the intro ends. Where the kernel refuses memory
 * files (memfd_create missing or blocked, or vm.memfd_noexec), it falls back to an unnamed
 * O_TMPFILE in $XDG_RUNTIME_DIR, then in /tmp, reopened read-only through /proc by its own
 * descriptor number (a file open for writing cannot be run; the caller's descriptors are left
 * alone). When nothing works it says why and exits 126, having run nothing. A damaged file (a
 * size field out of bounds, bits that run past the file's end, decoded bytes whose check
 * differs, or a file cut short, which faults when the decoder reads past its end) says
 * "intro: damaged file" and exits 126, having run nothing.
 *
 * Written by hand because the stub is not compressed, so each of its bytes is a byte of the
 * file: stub.c, the same decoder in C, was 4,108 bytes with gcc -Oz (every field of the model
 * through a 32-bit absolute address); here the model's state is one block addressed from %rbp
 * with 8-bit offsets, pointers are 32 bits (everything lives below 4 GiB), and the slot and
 * map pointers are recomputed rather than stored (bench/README.md size_steps). The model's
 * constants and tables come from model_constants.h, the file model.h reads them from; its
 * code is transcribed, each routine named after the C function it computes. The tables are
 * zeroed .bss at fixed addresses (stub.ld). Registers: %rbp the state, in the decoder r13-r15
 * the coder's x1, x2, x, r12 the next payload byte, ebx the coded bit. */
	.intel_syntax noprefix

#include "model_constants.h"

/* The model's state (model.h's Model), as offsets from %rbp = state + 128. */
	.set HISTORY, -128	/* the last eight bytes; then the word, the column: seen.bytes */
	.set WORD_HASH, -120
	.set COLUMN, -116
	.set PARTIAL, -112
	.set NIBBLE, -108
	.set BIT, -104
	.set POS, -100
	.set CODE_LO, -96
	.set CODE_HI, -92
	.set X_STATE, -88
	.set X_LEFT, -84
	.set X_OPCODE, -80
	.set X_MODRM, -76
	.set X_IMM, -72
	.set X_OP16, -68
	.set X_REXW, -64
	.set X_LAST, -60
	.set X_CONTEXT, -56
	.set MATCH_SLOT, -52
	.set MATCH_PTR, -48
	.set MATCH_LEN, -44
	.set P_MIX, -40
	.set APM_ROW, -36
	.set APM_INDEX, -32
	.set APM_WEIGHT, -28
	.set TARGET, -24	/* the coded bit's target: 65535 or 0 */
	.set END, -20		/* 8 bytes (4 used): the file's end in memory */
	.set ARGV, -12		/* 8 */
	.set ENVP, -4		/* 8 */
	.set MIXED, 4		/* [4] */
	.set WEIGHTS, 20	/* [4]: each mixer's weight set */
	.set INPUT, 36		/* [INPUTS]: model.h's inputs in another order (below) */
	/* The match model's input and the bias first, so that both are 8-bit offsets; each input
	 * meets only its own weight and the mixers' sums are exact, so the order is free. */
	.set IN_MATCH, INPUT
	.set IN_BIAS, INPUT + 4
	.set IN_SLOTS, INPUT + 8	/* [CONTEXTS] */
	.set IN_MAPS, IN_SLOTS + 4 * CONTEXTS	/* [CONTEXTS] */
	.set HASH, INPUT + 4 * INPUTS	/* [CONTEXTS] */
	.set BUCKET, HASH + 4 * CONTEXTS	/* [CONTEXTS] */

	.set SYS_write, 1
	.set SYS_open, 2
	.set SYS_close, 3
	.set SYS_rt_sigaction, 13
	.set SYS_exit, 60
	.set SYS_memfd_create, 319
	.set SYS_execveat, 322

	.section .text.start, "ax"
	.globl _start
_start:
	mov ebp, offset state + 128
	pop rcx			/* argc: argv is then at rsp */
	mov [rbp + ARGV], rsp
	lea rax, [rsp + rcx * 8 + 8]
	mov [rbp + ENVP], rax
	/* SIGXFSZ ignored (a file-size limit fails a write instead of killing us), the caller's
	 * action kept for the intro; SIGSEGV and SIGBUS: a damaged file (exec resets them). */
	xor eax, eax
	push rax
	push rax
	push rax
	push 1			/* SIG_IGN */
	mov rsi, rsp
	push rax		/* the fault action's mask, below */
	push 25
	pop rdi
	mov edx, offset xfsz_action
	call sigaction
	mov edx, offset faulted
	push rdx		/* the restorer: x86-64 delivers no signal without one */
	push 0x04000000		/* SA_RESTORER */
	push rdx
	mov rsi, rsp
	xor edx, edx
	push 11			/* SIGSEGV */
	pop rdi
	call sigaction
	push 7			/* SIGBUS */
	pop rdi
	call sigaction
	/* The file's end, from our first program header's size (stub.py): the file ends in four
	 * zero bytes, which the decoder may read past the bits' end. */
	mov eax, [rip + _start - 176 + 64 + 32]	/* p_filesz (stub.ld: _start at 176) */
	bts eax, 22		/* + 0x400000: the file is under 4 MiB (at worst an end too early) */
	mov [rbp + END], eax
	call decode

	mov edi, offset name
	mov esi, 0x11		/* MFD_CLOEXEC | MFD_EXEC (kernels with vm.memfd_noexec) */
0:	mov eax, SYS_memfd_create
	syscall
	cmp eax, -22		/* EINVAL: a kernel that knows no MFD_EXEC */
	jne 1f
	btr esi, 4		/* then MFD_CLOEXEC alone, once */
	jc 0b
1:	mov r13, rax		/* the error to report */
	test eax, eax
	js 2f
	mov r12, rax
	call write_all
	mov r13, rax
	test eax, eax
	jnz 2f
	mov rdi, r12
	call run
	mov r13, rax
2:	mov rdx, [rbp + ENVP]	/* $XDG_RUNTIME_DIR */
3:	mov rsi, [rdx]
	test rsi, rsi
	jz 4f
	add rdx, 8
	mov edi, offset xdg
	push 16
	pop rcx
	repe cmpsb
	jne 3b
	mov rdi, rsi
	call from_folder
4:	mov edi, offset tmp
	call from_folder
	mov eax, r13d
	neg eax
	mov edi, offset errors
	push 5
	pop rcx
	repne scasb
	mov esi, offset cannot
	jne fail
	mov esi, offset noexec
	cmp cl, 2
	jb fail
	mov esi, offset no_space

/* "intro: " and the message at rsi (a length byte, then its text) on stderr; status 126. */
fail:
	push rsi
	mov esi, offset prefix
	call say
	pop rsi
	call say
	push 126
	pop rdi
	push SYS_exit
syscall_rax:
	pop rax
	syscall
	ret
say:
	lodsb
	movzx edx, al
	push 2
	pop rdi
	push SYS_write
	jmp syscall_rax

/* A fault while decoding: the file was cut short (its pages past the end fault) or decodes to
 * garbage the filter trips on. Never returns, so its restorer is never used. */
faulted:
damaged:
	mov esi, offset damaged_file
	jmp fail

sigaction:			/* rt_sigaction(rdi, rsi, rdx, 8) */
	push 8
	pop r10
	push SYS_rt_sigaction
	jmp syscall_rax

/* The ELF (after the opcode tables) into the descriptor r12: 0, or the negative errno. */
write_all:
	mov ebx, X86_TABLES
1:	mov edx, [rip + payload]
	sub edx, ebx
	jbe 2f
	lea esi, [decoded + rbx]
	mov rdi, r12
	push SYS_write
	pop rax
	syscall
	add ebx, eax
	test eax, eax
	jg 1b
	jnz 3f
	push -28		/* no progress: as ENOSPC */
	pop rax
	ret
2:	xor eax, eax
3:	ret

/* Runs the ELF in descriptor rdi (returns only on failure, the negative errno in rax). */
run:
	push rdi
	push 25			/* SIGXFSZ back as the caller had it */
	pop rdi
	mov esi, offset xfsz_action
	xor edx, edx
	call sigaction
	pop rdi
	mov esi, offset name + 5	/* "" */
	mov rdx, [rbp + ARGV]
	mov r10, [rbp + ENVP]
	mov r8d, 0x1000		/* AT_EMPTY_PATH */
	mov eax, SYS_execveat
	syscall
	ret

/* Runs the ELF from an unnamed file in the folder rdi; an error other than "no such folder"
 * or "no O_TMPFILE there" becomes the one to report (r13). */
from_folder:
	mov esi, 020200002	/* O_TMPFILE | O_RDWR */
	mov edx, 0700
	push SYS_open
	pop rax
	syscall
	test eax, eax
	js 2f
	mov r12, rax
	call write_all
	test eax, eax
	jnz 1f
	/* Reopened through its /proc path by its own number, so that no descriptor the caller
	 * passed in is touched. */
	mov edi, offset proc_path + 24	/* zeroed: the path's end */
	mov eax, r12d
	push 10
	pop rcx
5:	xor edx, edx
	div ecx
	add dl, '0'
	dec edi			/* the buffer is below 4 GiB */
	mov [rdi], dl
	test eax, eax
	jnz 5b
	sub edi, 14
	push rdi
	mov esi, offset proc
	mov cl, 14
	rep movsb
	pop rdi
	mov esi, 02000000	/* O_RDONLY | O_CLOEXEC */
	push SYS_open
	pop rax
	syscall
1:	push rax
	mov rdi, r12
	push SYS_close
	pop rax
	syscall
	pop rax
	test eax, eax
	js 2f
	mov rdi, rax
	call run
2:	cmp eax, -2		/* ENOENT, EISDIR, EOPNOTSUPP */
	je 3f
	cmp eax, -21
	je 3f
	cmp eax, -95
	je 3f
	mov r13, rax
3:	ret

/* decode.h's cm_decode of `payload` into `decoded`; a damaged payload ends in `damaged`. */
decode:
	/* model_init: stretch, squash's inverse; the counters' rates 2/(2n+3) */
	mov esi, -2047
	xor edi, edi
1:	mov eax, esi
	call squash
2:	cmp edi, eax
	jg 3f
	mov [stretch + rdi * 2], si
	inc edi
	jmp 2b
3:	inc esi
	bt edi, 12
	jnc 1b			/* until all 4096 are filled (squash(2047) is 4095) */
	push 127		/* the loops count down: each step is independent of the others */
	pop rcx
4:	lea esi, [rcx + rcx + 3]
	mov eax, 131072
	xor edx, edx
	div esi
	mov [rate + rcx * 4], eax
	dec ecx
	jns 4b
	push 1
	pop rax
	mov [rbp + PARTIAL], eax
	mov [rbp + NIBBLE], eax
	inc byte ptr [rbp + IN_BIAS + 1]	/* the mixers' bias input: 256 */
	mov rax, [rip + payload + 4]
	mov [rbp + CODE_LO], rax	/* and CODE_HI */
	mov r12d, offset payload + 20
	mov r15d, [r12 - 4]
	bswap r15d		/* x: the first four bytes, the first the highest */
	xor r13d, r13d		/* x1 */
	or r14d, -1		/* x2 */
5:	call predict
	mov ecx, r14d
	sub ecx, r13d
	imul rax, rcx
	shr rax, 12
	add eax, r13d		/* mid */
	xor ebx, ebx
	cmp r15d, eax
	ja 6f
	inc ebx			/* y = 1 */
	mov r14d, eax
	jmp 7f
6:	lea r13d, [rax + 1]
7:	call update
10:	mov eax, r13d
	xor eax, r14d
	shr eax, 24
	jnz 9f
	cmp r12d, [rbp + END]
	jae damaged
	shl r13d, 8
	shl r14d, 8
	or r14b, -1
	shl r15d, 8
	mov r15b, [r12]
	inc r12
	jmp 10b
9:	mov eax, [rbp + POS]	/* until the size's bytes are decoded */
	cmp eax, [rip + payload]
	jb 5b
8:	/* the x86 filter undone over [code_lo, code_hi): call and jump targets back to relative */
	mov ecx, [rbp + CODE_LO]
1:	lea eax, [rcx + 6]
	cmp eax, [rbp + CODE_HI]
	ja 4f
	mov eax, [decoded + rcx]	/* the opcode in al, the next byte in ah */
	push 1
	pop rdx
	cmp al, 0xe8
	je 3f
	cmp al, 0xe9
	je 3f
	cmp al, 0xff
	jne 2f
	cmp ah, 0x15
	je 5f
	cmp ah, 0x25
	jne 2f
5:	inc edx
3:	add ecx, edx
	lea eax, [rcx + 4]
	sub [decoded + rcx], eax
	lea ecx, [rax - 1]
2:	inc ecx
	jmp 1b
4:	/* decode.h's cm_check: FNV-1a of the decoded bytes */
	mov eax, 2166136261
	mov ecx, [rip + payload]
	mov esi, offset decoded
	jrcxz 7f
6:	xor al, [rsi]
	imul eax, eax, 16777619
	inc esi
	loop 6b
7:	cmp eax, [rip + payload + 12]
	jne damaged
	ret

/* model.h's squash: log-odds eax (1/256 units) to a 12-bit probability in eax; uses edx, r11. */
squash:
	mov edx, 2047
	cmp eax, edx
	cmovg eax, edx
	neg edx
	cmp eax, edx
	cmovl eax, edx
	mov r11d, eax
	and r11d, 127		/* w */
	sar eax, 7
	add eax, 16
	movzx edx, word ptr [squash_knots + 2 + rax * 2]
	movzx eax, word ptr [squash_knots + rax * 2]
	sub edx, eax		/* (K[d] * (128 - w) + K[d + 1] * w + 64) >> 7, the same sum */
	imul edx, r11d
	shl eax, 7
	lea eax, [rax + rdx + 64]
	shr eax, 7
	ret

/* A counter eax's probability, stretched: model.h's model_stretch[probability(eax)]. */
stretch_of:
	shr eax, 20
	xor ah, 8
	movsx eax, word ptr [stretch + rax * 2]
	ret

/* Context ecx's slot (rsi) and history-map entry (rdi), as model_predict finds them. */
slot_of:
	mov esi, [rbp + rcx * 4 + BUCKET]
	mov eax, [rbp + NIBBLE]
	lea esi, [rsi + rax * 4]
	xor eax, eax
	mov ah, cl
	mov al, [rsi]
	lea edi, [maps + rax * 4]
	ret

/* Probability-map bin ecx (0 or 1) of model_predict's row: eax its value (apm_bin), edx its
 * weight, rdi its address. */
apm_bin:
	mov esi, [rbp + APM_INDEX]
	add esi, ecx
	movzx eax, word ptr [squash_knots + rsi * 2]
	shl eax, 4
	mov edi, [rbp + APM_ROW]
	lea edi, [rdi + rsi * 2]
	add ax, [rdi]
	movzx eax, ax
	mov edx, [rbp + APM_WEIGHT]
	test ecx, ecx
	jnz 1f
	neg edx
	sub edx, -128		/* 128 - the weight, an 8-bit immediate */
1:	ret

/* model_predict: the probability that the next bit is 1 in eax (1..4095). */
predict:
	push CONTEXTS - 1	/* each context's inputs apart from the others' */
	pop rcx
1:	test byte ptr [rbp + BIT], 3
	jnz 2f			/* a nibble's 15 slots share one 64-byte line */
	imul eax, [rbp + PARTIAL], 0x9E3779B1
	add eax, [rbp + rcx * 4 + HASH]
	imul eax, eax, 0x2545F491
	shrd eax, ecx, 32 - TABLE_BITS	/* the context in the top bits: its own table */
	and al, -16
	lea eax, [tables + rax * 4]
	mov [rbp + rcx * 4 + BUCKET], eax
2:	call slot_of
	mov eax, [rsi]
	call stretch_of
	mov [rbp + rcx * 4 + IN_SLOTS], eax
	mov eax, [rdi]
	call stretch_of
	mov [rbp + rcx * 4 + IN_MAPS], eax
	dec ecx
	jns 1b
	/* the match model */
	xor eax, eax
	mov [rbp + MATCH_SLOT], eax
	mov [rbp + IN_MATCH], eax
	mov eax, [rbp + MATCH_LEN]
	test eax, eax
	jz 4f
	mov edx, [rbp + MATCH_PTR]
	movzx edx, byte ptr [decoded + rdx]
	inc dh			/* expected: the byte after the match, after a leading 1 */
	mov cl, 8
	sub cl, [rbp + BIT]
	mov esi, edx
	shr esi, cl
	cmp esi, [rbp + PARTIAL]
	jne 3f
	cmp eax, MATCH_VERIFY
	jb 5f
	push MATCH_VERIFY - 1
	pop rax
5:	dec cl
	shr edx, cl
	and edx, 1
	lea eax, [rdx + rax * 2]
	lea eax, [match_map + rax * 4]
	mov [rbp + MATCH_SLOT], eax
	mov eax, [rax]
	call stretch_of
	mov [rbp + IN_MATCH], eax
	jmp 4f
3:	and dword ptr [rbp + MATCH_LEN], 0
4:
	/* the mixers' weight sets: the bits so far and the match length; the previous byte; the
	 * byte before it; the instruction state or the position's parity, with the bit */
	mov eax, [rbp + MATCH_LEN]
	xor edx, edx		/* 256 * the length's class: none, under 16, under 32, longer */
	cmp eax, 1
	sbb dh, -1
	cmp eax, 16
	sbb dh, -1
	cmp eax, 32
	sbb dh, -1
	add edx, [rbp + PARTIAL]
	mov [rbp + WEIGHTS], edx
	movzx eax, byte ptr [rbp + HISTORY]
	add ah, 1024 >> 8
	mov [rbp + WEIGHTS + 4], eax
	movzx eax, byte ptr [rbp + HISTORY + 1]
	add ah, 1280 >> 8
	mov [rbp + WEIGHTS + 8], eax
	mov eax, [rbp + POS]
	and eax, 1
	cmp dword ptr [rbp + X_CONTEXT], 0
	je 7f
	mov eax, [rbp + X_STATE]
	add eax, 2
7:	shl eax, 3
	add eax, [rbp + BIT]
	add ah, 1536 >> 8
	mov [rbp + WEIGHTS + 12], eax
	/* four mixers, then the final one over their log-odds */
	xor r10d, r10d
	push MIXERS - 1		/* the sums are exact: any order */
	pop rcx
1:	imul esi, [rbp + rcx * 4 + WEIGHTS], 4 * INPUTS
	add esi, offset weights
	mov [rbp + rcx * 4 + WEIGHTS], esi
	xor r9d, r9d
	push INPUTS - 1
	pop rdx
2:	mov eax, [rsi + rdx * 4]
	add eax, WEIGHT_START
	cdqe
	movsxd rdi, dword ptr [rbp + rdx * 4 + INPUT]
	imul rax, rdi
	add r9, rax
	dec edx
	jns 2b
	sar r9, 16
	mov eax, r9d
	call squash
	mov [rbp + rcx * 4 + MIXED], eax
	movsx rax, word ptr [stretch + rax * 2]
	mov edx, [final + rcx * 4]
	add edx, FINAL_START
	movsxd rdx, edx
	imul rax, rdx
	add r10, rax
	dec ecx
	jns 1b
	sar r10, 16
	mov eax, r10d
	call squash
	mov [rbp + P_MIX], eax
	/* the adaptive probability map keyed by the previous byte */
	movsx eax, word ptr [stretch + rax * 2]
	add eax, 2048
	mov edx, eax
	and edx, 127
	mov [rbp + APM_WEIGHT], edx
	shr eax, 7
	mov [rbp + APM_INDEX], eax
	mov eax, [rbp + PARTIAL]	/* under 256 */
	mov ah, [rbp + HISTORY]
	imul eax, eax, 66
	add eax, offset apm
	mov [rbp + APM_ROW], eax
	xor ecx, ecx
	call apm_bin
	imul eax, edx
	push rax
	inc ecx
	call apm_bin
	imul eax, edx
	pop rdx
	add eax, edx
	sar eax, 11		/* refined */
	imul eax, eax, 3
	add eax, [rbp + P_MIX]
	sar eax, 2		/* 0..4095: only 0 needs clamping */
	jnz 3f
	inc eax
3:	ret

/* model.h's update: the counter at rsi learns the bit (TARGET, ebx), its count up to r10d;
 * uses eax, edx, edi. */
counter:
	push rcx
	movzx ecx, byte ptr [rsi + 1]	/* n (bit 15 is never set) */
	movzx eax, word ptr [rsi + 2]
	xor ah, 0x80		/* p */
	mov edi, eax
	neg eax
	add eax, [rbp + TARGET]
	imul dword ptr [rate + rcx * 4]
	shrd eax, edx, 16	/* (target - p) * rate >> 16 */
	add eax, edi
	shl eax, 16
	btc eax, 31
	xchg eax, edi
	cmp ecx, r10d
	adc ecx, 0
	movzx eax, byte ptr [rsi]
	lea eax, [rbx + rax * 2]	/* the bits seen, the last seven once the top one is set */
	shl ah, 7
	or al, ah
	mov ah, cl
	or eax, edi
	mov [rsi], eax
	pop rcx
	ret

/* model_update with the coded bit y (ebx). */
update:
	imul eax, ebx, 65535
	mov [rbp + TARGET], eax
	push CONTEXTS - 1	/* each context's counters apart from the others' */
	pop rcx
1:	call slot_of
	push SLOT_LIMIT
	pop r10
	push rdi
	call counter
	pop rsi
	mov r10b, MAP_LIMIT
	call counter
	dec ecx
	jns 1b
	mov esi, [rbp + MATCH_SLOT]
	test esi, esi
	jz 2f
	call counter
2:	mov eax, ebx
	shl eax, 12
	mov r8d, eax
	sub r8d, [rbp + P_MIX]
	push MIXERS - 1		/* the four weight sets are apart */
	pop rcx
3:	mov esi, [rbp + rcx * 4 + WEIGHTS]
	mov edi, [rbp + rcx * 4 + MIXED]
	mov r9d, eax
	sub r9d, edi		/* this mixer's error */
	movsx edi, word ptr [stretch + rdi * 2]
	imul edi, r8d
	sar edi, FINAL_SHIFT
	add [final + rcx * 4], edi
	push INPUTS - 1
	pop rdx
4:	mov edi, [rbp + rdx * 4 + INPUT]
	imul edi, r9d
	sar edi, MIXER_SHIFT
	add [rsi + rdx * 4], edi
	dec edx
	jns 4b
	dec ecx
	jns 3b
	push 1			/* the two bins are apart */
	pop rcx
5:	call apm_bin
	mov esi, [rbp + TARGET]
	sub esi, eax
	imul esi, edx
	sar esi, 13
	add [rdi], si
	dec ecx
	jns 5b
	/* the bits of the byte so far */
	mov eax, [rbp + PARTIAL]
	lea eax, [rbx + rax * 2]
	mov [rbp + PARTIAL], eax
	mov edx, [rbp + NIBBLE]
	lea edx, [rbx + rdx * 2]
	mov ecx, [rbp + BIT]
	cmp cl, 3
	jne 6f
	push 1
	pop rdx
6:	mov [rbp + NIBBLE], edx
	inc ecx
	mov [rbp + BIT], ecx
	cmp cl, 8
	jae 1f
	ret
1:	/* a whole byte: stored, and the contexts move */
	movzx ebx, al
	mov edx, [rbp + POS]
	mov [decoded + rdx], al
	inc dword ptr [rbp + POS]
	shl qword ptr [rbp + HISTORY], 8
	mov [rbp + HISTORY], al
	push 1
	pop rax
	mov [rbp + PARTIAL], eax
	mov [rbp + NIBBLE], eax
	and dword ptr [rbp + BIT], 0
	mov eax, ebx
	or al, 32
	sub al, 'a'
	cmp al, 'z' - 'a'
	ja 1f
	add al, 'a'
	add eax, [rbp + WORD_HASH]
	imul eax, eax, 0x3D4D51CB
	jmp 2f
1:	xor eax, eax
2:	mov [rbp + WORD_HASH], eax
	cmp dword ptr [rbp + MATCH_LEN], 0
	je 3f
	inc dword ptr [rbp + MATCH_LEN]
	inc dword ptr [rbp + MATCH_PTR]
3:	mov rax, [rbp + HISTORY]
	shl rax, 24
	mov rcx, 0x9E3779B97F4A7C15
	imul rax, rcx
	shr rax, 64 - MATCH_BITS
	lea esi, [match_positions + rax * 4]
	mov eax, [rsi]		/* the last position after the same five bytes */
	cmp dword ptr [rbp + MATCH_LEN], 0
	jne 5f
	test eax, eax
	jz 5f
	xor ecx, ecx
4:	cmp ecx, MATCH_VERIFY
	jae 6f
	cmp eax, ecx
	jbe 6f
	mov edi, eax
	sub edi, ecx
	mov r8d, [rbp + POS]
	sub r8d, ecx
	mov dl, [decoded - 1 + rdi]
	cmp dl, [decoded - 1 + r8]
	jne 6f
	inc ecx
	jmp 4b
6:	cmp ecx, MATCH_MIN
	jb 5f
	mov [rbp + MATCH_LEN], ecx
	mov [rbp + MATCH_PTR], eax
5:	mov eax, [rbp + POS]
	mov [rsi], eax
	cmp eax, [rbp + CODE_LO]
	jbe 7f
	cmp eax, [rbp + CODE_HI]
	ja 7f
	call x86_step
	jmp 8f
7:	and dword ptr [rbp + X_STATE], 0
	and dword ptr [rbp + X_CONTEXT], 0
8:	mov eax, [rbp + X_CONTEXT]
	shl eax, 8
	mov al, [rbp + POS]
	and al, 7
	mov [rbp + COLUMN], eax
	/* each context's hash of the bytes its selector picks */
	push CONTEXTS - 1
	pop rcx
1:	mov eax, ecx
	movzx edx, word ptr [context_bytes + rcx * 2]
	xor esi, esi
2:	shr edx, 1
	jnc 3f
	movzx edi, byte ptr [rbp + HISTORY + rsi]
	lea eax, [rax + rdi + 1]
	imul eax, eax, 0x2F0B3C5D
3:	inc esi
	test edx, edx
	jnz 2b
	mov edx, eax
	shr edx, 15
	xor eax, edx
	mov [rbp + rcx * 4 + HASH], eax
	dec ecx
	jns 1b
9:	ret

/* model.h's x86_step over the byte ebx. */
x86_step:
	mov eax, ebx
	mov edx, [rbp + X_MODRM]
	shr edx, 6		/* mod */
	mov ecx, [rbp + X_STATE]
	jrcxz 5f
	loop 1f
	cmp al, 0x38		/* after 0F */
	je 11f
	cmp al, 0x3a
	je 11f
	inc ah
	jmp 19f
11:	mov byte ptr [rbp + X_STATE], 2
	mov [rbp + X_OPCODE], eax
	jmp 20f
1:	loop 2f
	mov ah, 3		/* after 0F 38 or 0F 3A */
	cmp byte ptr [rbp + X_OPCODE], 0x38
	jne 19f
	dec ah
	jmp 19f
5:	mov cl, al		/* prefixes, escapes, opcodes */
	and cl, 0xf0
	cmp cl, 0x40
	jne 7f
	and al, 8
	mov [rbp + X_REXW], eax
	jmp 20f
7:	cmp al, 0x66
	jne 8f
	mov byte ptr [rbp + X_OP16], 1
	jmp 20f
8:	cmp al, 0x0f
	jne 17f
	mov byte ptr [rbp + X_STATE], 1
	jmp 20f
17:	mov edi, offset prefixes
	push 5
	pop rcx
	repne scasb
	je 20f
19:	jmp 6f			/* 19 and 20: within a short jump of the blocks above and of 6, 10 */
20:	jmp 10f
2:	loop 3f
	mov [rbp + X_MODRM], eax	/* ModRM */
	mov edx, eax
	shr edx, 6
	mov ecx, [rbp + X_OPCODE]
	or cl, 1
	cmp ecx, 0xf7
	jne 12f
	test al, 0x30		/* test r/m, imm */
	jnz 12f
	push 1
	pop rcx
	test byte ptr [rbp + X_OPCODE], 1
	jz 13f
	mov ecx, [rbp + X_OP16]	/* 4 - 2 * operand16: four bytes, two after 66 */
	neg ecx
	lea ecx, [rcx + rcx + 4]
13:	mov [rbp + X_IMM], ecx
12:	cmp dl, 3
	je 9f
	mov cl, al
	and cl, 7
	cmp cl, 4
	jne 9f
	mov byte ptr [rbp + X_STATE], 4
	jmp 10f
3:	loop 4f
9:	xor ecx, ecx		/* the displacement after ModRM or SIB: by mod, and base 5 */
	dec edx
	jz 18f			/* mod 1 */
	dec edx
	jz 16f			/* mod 2 */
	jns 15f			/* mod 3 */
	and al, 7
	cmp al, 5
	jne 15f
16:	mov cl, 4
	jmp 15f
18:	inc ecx
	jmp 15f
4:	dec dword ptr [rbp + X_LEFT]	/* a displacement's or immediate's byte */
	jnz 10f
	and dword ptr [rbp + X_IMM], 0
	xor ecx, ecx
15:	call after_address
	jmp 10f
6:	call x86_opcode
10:	mov ecx, [rbp + X_STATE]	/* the instruction context */
	mov eax, [rbp + X_OPCODE]
	test ecx, ecx
	cmovz eax, [rbp + X_LAST]
	shl eax, 4
	lea edx, [rcx + 1]
	or eax, edx
	cmp cl, 5
	jne 2f
	mov edx, [rbp + X_LEFT]
	shl edx, 14
	or eax, edx
2:	cmp cl, 4
	jb 3f
	mov edx, [rbp + X_MODRM]
	shr edx, 3
	shl edx, 18
	or eax, edx
3:	mov edx, [rbp + X_REXW]	/* 0 or 8: REX.W in bit 23 */
	shl edx, 20
	or eax, edx
	mov [rbp + X_CONTEXT], eax
	ret

/* The opcode eax (its map in bits 8-9): what follows it, from the opcode tables. */
x86_opcode:
	mov [rbp + X_OPCODE], eax
	movzx ecx, ah		/* the map */
	cmp cl, 1
	jbe 1f
	lea edx, [rcx + rcx - 3]	/* 0F 38 and 0F 3A: ModRM; an immediate byte after 3A */
	jmp 2f
1:	shl ecx, 7
	mov dl, al
	shr dl, 1
	add cl, dl
	movzx edx, byte ptr [decoded + rcx]
	test al, 1
	jz 2f
	shr edx, 4
2:	mov eax, edx
	shr eax, 1
	and eax, 3
	jz 5f			/* none */
	dec eax
	jz 3f
	dec eax
	jz 4f
	mov eax, [rbp + X_REXW]	/* 4 + 4 * rex_w (rex_w is the REX byte's bit 3) */
	inc eax
	shl eax, 2
	jmp 5f
4:	mov eax, [rbp + X_OP16]	/* 4 - 2 * operand16 */
	neg eax
	lea eax, [rax + rax + 4]
	jmp 5f
3:	inc eax			/* one byte */
5:	mov [rbp + X_IMM], eax
	test dl, 1
	jz 6f
	mov byte ptr [rbp + X_STATE], 3
	ret
6:	xor ecx, ecx
/* The ModRM and SIB bytes done, with ecx bytes of displacement to come. */
after_address:
	mov edx, [rbp + X_IMM]
	mov eax, ecx
	or eax, edx
	jnz 1f
	mov eax, [rbp + X_OPCODE]	/* the instruction is over */
	mov [rbp + X_LAST], eax
	mov [rbp + X_STATE], ecx	/* ecx and edx are 0 here */
	mov [rbp + X_OP16], ecx
	mov [rbp + X_REXW], ecx
	ret
1:	mov byte ptr [rbp + X_STATE], 5
	add ecx, edx
	mov [rbp + X_LEFT], ecx
	ret

	.section .rodata
/* model.h's SQUASH_KNOTS and CONTEXT_BYTES */
squash_knots:
	.short SQUASH_VALUES
errors:	.byte 28, 27, 122	/* ENOSPC, EFBIG, EDQUOT: no space */
	.byte 13, 1		/* EACCES, EPERM: noexec */
prefixes:
	.byte 0xf2, 0xf3, 0x67, 0xf0, 0x64
context_bytes:
	.short CONTEXT_SELECTORS
xdg:	.ascii "XDG_RUNTIME_DIR="
proc:	.ascii "/proc/self/fd/"
name:	.asciz "intro"
tmp:	.asciz "/tmp"
	.macro message label, text
\label:	.byte 2f - 1f
1:	.ascii "\text"
2:
	.endm
	message prefix, "intro: "
	message damaged_file, "damaged file\n"
	message no_space, "no space to unpack\n"
	message noexec, "cannot run from memory or /tmp (noexec?)\n"
	message cannot, "cannot unpack\n"

	.bss
	.balign 64
decoded:	.skip MAX_INPUT
tables:		.skip CONTEXTS << (TABLE_BITS + 2)
maps:		.skip CONTEXTS * 256 * 4
match_positions: .skip 4 << MATCH_BITS
match_map:	.skip MATCH_VERIFY * 2 * 4
weights:	.skip MIXER_SETS * INPUTS * 4
final:		.skip MIXERS * 4
apm:		.skip 65536 * 33 * 2
stretch:	.skip 4096 * 2
rate:		.skip 128 * 4
xfsz_action:	.skip 32	/* SIGXFSZ's action as we found it, for the intro */
proc_path:	.skip 32	/* "/proc/self/fd/" and the descriptor's number */
state:		.skip 128 + BUCKET + 4 * CONTEXTS
