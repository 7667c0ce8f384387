/*
 * test_io.c — the io module's test program: runs every suite (one file each). Each suite uses
 * pw_check.h in its own translation unit and returns 1 when any of its checks failed.
 */
#include <stdio.h>

int suite_csv(void);
int suite_campaign(void);
int suite_real(void);
int suite_misc(void);
int suite_par(void);
int suite_output(void);
int suite_stream(void);
int suite_profile(void);
int suite_peaks(void);
int suite_campaign_write(void);
int suite_yaml(void);
int suite_psd_table(void);

int main(void)
{
    int failed = 0;
    failed += suite_csv();
    failed += suite_campaign();
    failed += suite_real();
    failed += suite_misc();
    failed += suite_par();
    failed += suite_output();
    failed += suite_stream();
    failed += suite_profile();
    failed += suite_peaks();
    failed += suite_campaign_write();
    failed += suite_yaml();
    failed += suite_psd_table();
    fprintf(stderr, "test_io: %d suite(s) failed\n", failed);
    return failed ? 1 : 0;
}
