/* main.c - the gyrokit host CLI: option handling and subcommand dispatch.
 * Subcommands are registered in commands.def (one line each). */
#include <stdio.h>
#include <string.h>

#include "cli_util.h"
#include "gyrokit/gk_common.h"

#define GK_CMD(id, name, help) int gk_cmd_##id(int argc, char **argv);
#include "commands.def"
#undef GK_CMD

typedef struct {
    const char *name;
    const char *help;
    int (*fn)(int, char **);
} command;

static int cmd_version(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    gk_cli_printf("gyrokit %s (real type %s)\n", gk_version(), gk_real_name());
    return gk_cli_finish(NULL, GK_EXIT_OK);
}

static const command commands[] = {
#define GK_CMD(id, name, help) {name, help, gk_cmd_##id},
#include "commands.def"
#undef GK_CMD
    {"version", "print the version and the real type", cmd_version},
};

static void usage(FILE *f)
{
    size_t i;
    fprintf(f, "usage: gyrokit [--help] [--version] <command> [options]\n"
               "\n"
               "Host front end of the gyrokit gyroscope firmware library.\n"
               "Exit status: 0 ok, 2 usage error, 3 input, numerical or output error.\n"
               "Every command: -h/--help, --version, --opt value or --opt=value, '-' for stdin.\n"
               "\ncommands:\n");
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-14s %s\n", commands[i].name, commands[i].help);
    fprintf(f, "\n'gyrokit <command> --help' describes a command.\n");
}

int main(int argc, char **argv)
{
    size_t i;
    if (argc < 2) {
        usage(stderr);
        return GK_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(stdout);
        return gk_cli_finish(NULL, GK_EXIT_OK);
    }
    if (strcmp(argv[1], "--version") == 0) return cmd_version(0, NULL);
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++) {
        if (strcmp(argv[1], commands[i].name) == 0) return commands[i].fn(argc - 1, argv + 1);
    }
    fprintf(stderr, "gyrokit: unknown command '%s' (try 'gyrokit --help')\n", argv[1]);
    return GK_EXIT_USAGE;
}
